#pragma once
// Files that are either the old or the new version, never half-written: write a temporary
// file beside the target, flush it to disk, then rename over the target.
#include <filesystem>
#include <string_view>

namespace reach {

// Throws std::runtime_error with the path and errno text on failure; the target is then
// untouched and the temporary file removed.
void writeFileAtomically(const std::filesystem::path& path, std::string_view contents);

}  // namespace reach
