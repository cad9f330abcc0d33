#include "reach/nn/binary_io.h"

#include <fstream>
#include <sstream>

#include "reach/common/atomic_file.h"
#include "reach/common/file_checks.h"

namespace reach::nn {

void saveBytes(const std::string& path, const std::string& bytes) {
  writeFileAtomically(path, bytes);
}

std::string loadBytes(const std::string& path) {
  // No size limit: an agent file with its replay's frames is legitimately gigabytes.
  if (const auto problem = fileProblem(path)) throw std::runtime_error(path + " is " + *problem);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace reach::nn
