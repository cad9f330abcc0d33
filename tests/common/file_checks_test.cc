#include "reach/common/file_checks.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace reach {
namespace {

TEST(FileChecks, RefusesWhatIsNotAFileOrFarTooLarge) {
  const auto dir = std::filesystem::temp_directory_path() / "reach_file_checks_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "folder");
  std::ofstream(dir / "small") << std::string(2048, 'x');
  EXPECT_FALSE(fileProblem(dir / "small"));
  EXPECT_FALSE(fileProblem(dir / "small", 2048));
  EXPECT_EQ(fileProblem(dir / "small", 1024), "2048 bytes, over the 1 KiB limit");
  EXPECT_EQ(fileProblem(dir / "small", 1 << 20), std::nullopt);
  EXPECT_EQ(fileProblem(dir / "small", 1000), "2048 bytes, over the 1000 bytes limit");
  EXPECT_EQ(fileProblem(dir / "folder"), "not a regular file");
  EXPECT_EQ(fileProblem("/dev/zero"), "not a regular file");
  EXPECT_FALSE(fileProblem(dir / "absent"));  // the open that follows says why
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace reach
