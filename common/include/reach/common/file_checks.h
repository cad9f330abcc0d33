#pragma once
// Files that are read whole (configs, scenes, robot descriptions, manifests, archives, PNGs): a
// folder, a FIFO or a device is no such file (the last two would be read without end), and one
// far larger than its format ever is is the wrong file. Both are refused before a byte is read.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>

namespace reach {

inline constexpr std::uintmax_t kNoSizeLimit = std::numeric_limits<std::uintmax_t>::max();

// Why path is unfit to be read whole ("not a regular file", "N bytes, over the 16 MiB limit"),
// or nullopt when it is fit or cannot be examined (the open that follows says why).
std::optional<std::string> fileProblem(const std::filesystem::path& path,
                                       std::uintmax_t max_bytes = kNoSizeLimit);

}  // namespace reach
