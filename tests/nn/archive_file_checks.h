#pragma once
// Archive files that lie (reach/nn/archive_file.h: agents, vision models): a flipped bit, a
// truncation, an empty file and a foreign one are each refused with an error that names the
// file and what is wrong.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <stdexcept>
#include <string>

namespace reach::test {

// load() must throw std::runtime_error whose message holds `words`.
inline void expectRefused(const std::function<void()>& load, const std::string& words) {
  try {
    load();
    ADD_FAILURE() << "loaded (expected: " << words << ")";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

// load(path) must throw std::runtime_error for each lie written over path's good model;
// kind: the words every such error starts its complaint with ("CNN model").
inline void expectFilesThatLieRefused(const std::string& path, const std::string& file_name,
                                      const std::string& kind,
                                      const std::function<void(const std::string&)>& load) {
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(bytes.size(), 16u);
  const auto expectError = [&](const std::string& content, const std::string& words) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << content;
    try {
      load(path);
      ADD_FAILURE() << "loaded a file that lies (" << words << ")";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file_name), std::string::npos) << e.what();
    }
  };
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  expectError(flipped, "damaged");
  expectError(bytes.substr(0, bytes.size() / 2), kind);
  expectError("", "too short");
  expectError(std::string(100, 'x'), kind);
}

}  // namespace reach::test
