// Scratch folders for the app tests. ctest -j runs the tests of one executable in parallel
// processes, so a folder is named for the running test: two tests never share one (a shared
// fixture folder once made one test's SetUp remove another's files). Each run replaces the
// previous run's folder instead of piling up new ones.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace reach::agent::test {

// An absent folder under the temporary directory, unique to the running test.
inline std::filesystem::path scratchPath(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string id = info ? std::string(info->test_suite_name()) + "." + info->name() : "none";
  for (char& c : id) {
    if (c == '/') c = '_';  // parameterised tests
  }
  const auto d = std::filesystem::temp_directory_path() / ("reach_" + id + "_" + name);
  std::filesystem::remove_all(d);
  return d;
}

// The same, created empty.
inline std::filesystem::path scratchDir(const std::string& name) {
  auto d = scratchPath(name);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace reach::agent::test
