#include "reach/common/utf8.h"

#include <gtest/gtest.h>

#include <string>

namespace reach {
namespace {

TEST(Utf8, AcceptsWellFormedText) {
  for (const std::string s : {"", "plain ascii", "caf\xc3\xa9", "\xe2\x82\xac 5",
                              "\xf0\x9f\xa4\x96 robot", "\xef\xbf\xbd", "\xf4\x8f\xbf\xbf"}) {
    EXPECT_FALSE(firstInvalidUtf8(s)) << s;
  }
}

TEST(Utf8, FindsTheFirstIllFormedByte) {
  const std::pair<std::string, std::size_t> cases[] = {
      {"caf\xe9", 3},                 // Latin-1
      {"ok\xc3", 2},                  // cut short
      {"\xc0\xaf", 0},                // overlong '/'
      {"\xe0\x80\xaf", 0},            // overlong, three bytes
      {"a\xed\xa0\x80", 1},           // a UTF-16 surrogate
      {"\xf4\x90\x80\x80", 0},        // past U+10FFFF
      {"\xf5\x80\x80\x80", 0},        // no such lead byte
      {"ab\x80", 2},                  // a lone continuation byte
      {"\xe2\x82x", 0},               // a continuation byte missing
      {std::string("a\0\xff", 3), 2}  // NUL is well-formed; 0xFF never is
  };
  for (const auto& [text, at] : cases) {
    const auto bad = firstInvalidUtf8(text);
    ASSERT_TRUE(bad) << text;
    EXPECT_EQ(*bad, at) << text;
  }
}

}  // namespace
}  // namespace reach
