#include "reach/common/file_checks.h"

namespace reach {
namespace {

std::string sizeText(std::uintmax_t bytes) {
  if (bytes % (1 << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  if (bytes % (1 << 10) == 0) return std::to_string(bytes >> 10) + " KiB";
  return std::to_string(bytes) + " bytes";
}

}  // namespace

std::optional<std::string> fileProblem(const std::filesystem::path& path,
                                       std::uintmax_t max_bytes) {
  std::error_code ec;
  const auto type = std::filesystem::status(path, ec).type();
  if (ec) return std::nullopt;
  if (type != std::filesystem::file_type::regular) return "not a regular file";
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec || size <= max_bytes) return std::nullopt;
  return std::to_string(size) + " bytes, over the " + sizeText(max_bytes) + " limit";
}

}  // namespace reach
