#include "reach/common/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace reach {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(AtomicFile, ReplacesContentsAndLeavesNoTemporaries) {
  const auto dir = std::filesystem::temp_directory_path() / "reach_atomic_test";
  std::filesystem::remove_all(dir);
  const auto file = dir / "sub" / "out.txt";
  writeFileAtomically(file, "first");
  writeFileAtomically(file, "second, longer");
  EXPECT_EQ(slurp(file), "second, longer");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(file.parent_path()))
    ++entries;
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, FailureLeavesTheTargetUntouched) {
  const auto dir = std::filesystem::temp_directory_path() / "reach_atomic_test2";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "target_is_a_dir");
  std::ofstream(dir / "target_is_a_dir" / "keep") << "x";
  EXPECT_THROW(writeFileAtomically(dir / "target_is_a_dir", "data"), std::runtime_error);
  EXPECT_TRUE(std::filesystem::exists(dir / "target_is_a_dir" / "keep"));
  std::filesystem::remove_all(dir);
}

// What a killed writer leaves: ".NAME.tmp.PID.N". Only such names go; others stay.
TEST(AtomicFile, RemovesTheTemporariesOfKilledWritesOnly) {
  const auto dir = std::filesystem::temp_directory_path() / "reach_atomic_test3";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / ".sub.tmp.1.2");
  const char* left[] = {".agent-000002.bin.tmp.20354.17", ".MANIFEST.json.tmp.7.0"};
  const char* kept[] = {"agent-000002.bin", ".agent.tmp", ".x.tmp.12", ".x.tmp.a.1",
                        ".x.tmp.1.",        "x.tmp.1.2",  ".tmp.1.2"};
  for (const char* n : left) std::ofstream(dir / n) << "half";
  for (const char* n : kept) std::ofstream(dir / n) << "keep";
  EXPECT_EQ(removeLeftTemporaries(dir), 2);
  for (const char* n : left) EXPECT_FALSE(std::filesystem::exists(dir / n)) << n;
  for (const char* n : kept) EXPECT_TRUE(std::filesystem::exists(dir / n)) << n;
  EXPECT_TRUE(std::filesystem::exists(dir / ".sub.tmp.1.2"));  // a folder, not a temporary
  EXPECT_EQ(removeLeftTemporaries(dir / "absent"), 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace reach
