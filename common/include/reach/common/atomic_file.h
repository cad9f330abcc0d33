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

// Removes the temporary files (".NAME.tmp.PID.N") that writeFileAtomically left in dir when
// its process died mid-write; returns how many. Only for a folder no other process writes
// (a locked run folder): a write in progress would lose its temporary. PIDs are not checked,
// since a restarted container reuses its dead predecessor's.
int removeLeftTemporaries(const std::filesystem::path& dir);

}  // namespace reach
