// Files for the network and RL tests. ctest runs every test twice at once (the AVX2 and the
// "generic." kernel runs), so a path is unique to the process: a shared checkpoint name once
// let one run load the other's file.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace reach::nn::test {

inline std::string tempPath(const std::string& name) {
  const std::string file = "reach_test_" + std::to_string(::getpid()) + "_" + name;
  return (std::filesystem::temp_directory_path() / file).string();
}

}  // namespace reach::nn::test
