#pragma once
// Files that are either the old or the new version, never half-written: write a temporary
// file beside the target, flush it to disk, then rename over the target.
#include <filesystem>
#include <string_view>

namespace reach {

// Throws std::runtime_error with the path and errno text on failure; the target is then
// untouched and the temporary file removed. durable = false skips the fsyncs: a crash of the
// process still leaves the old or the new file, a power loss may leave neither (for the many
// small files of a data set, whose index is written last and durably).
void writeFileAtomically(const std::filesystem::path& path, std::string_view contents,
                         bool durable = true);

}  // namespace reach
