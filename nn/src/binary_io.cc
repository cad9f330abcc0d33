#include "reach/nn/binary_io.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "reach/common/atomic_file.h"

namespace reach::nn {

void saveBytes(const std::string& path, const std::string& bytes) {
  writeFileAtomically(path, bytes);
}

std::string loadBytes(const std::string& path) {
  // A folder, a FIFO or a device (/dev/zero) is no archive, and the last two never end.
  std::error_code ec;
  const auto type = std::filesystem::status(path, ec).type();
  if (!ec && type != std::filesystem::file_type::regular) {
    throw std::runtime_error(path + " is not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace reach::nn
