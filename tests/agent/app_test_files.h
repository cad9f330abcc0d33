// Files and options the app tests share: whole files in and out, and a training run that
// prints nothing.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "reach/agent/trainer.h"

namespace reach::agent::test {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void spit(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

inline TrainOptions quiet(const std::filesystem::path& out, bool resume = false) {
  TrainOptions o;
  o.out_dir = out.string();
  o.resume = resume;
  o.progress_stream = nullptr;
  return o;
}

}  // namespace reach::agent::test
