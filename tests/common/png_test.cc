// The libpng codec: lossless round trips and a clear error for bytes that are not a PNG.
#include "reach/common/png.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace reach::png {
namespace {

RgbImage gradient(int w, int h) {
  RgbImage im{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  for (std::size_t i = 0; i < im.rgb.size(); ++i)
    im.rgb[i] = static_cast<std::uint8_t>(i * 37 % 251);
  return im;
}

TEST(Png, RoundTripIsLosslessForOddSizes) {
  for (auto [w, h] : {std::pair{1, 1}, {120, 120}, {37, 5}}) {
    const RgbImage im = gradient(w, h);
    const std::string bytes = encode(im);
    EXPECT_EQ(bytes.substr(1, 3), "PNG");
    const RgbImage back = decode(bytes);
    EXPECT_EQ(back.width, w);
    EXPECT_EQ(back.height, h);
    EXPECT_EQ(back.rgb, im.rgb);
  }
}

TEST(Png, WrongBufferSizeIsRefused) {
  const std::vector<std::uint8_t> rgb(10);
  EXPECT_THROW(encode(2, 2, rgb.data(), rgb.size()), std::invalid_argument);
  EXPECT_THROW(encode(0, 2, rgb.data(), 0), std::invalid_argument);
}

TEST(Png, DamagedBytesGiveAClearError) {
  const std::string good = encode(gradient(16, 16));
  EXPECT_THROW(decode(""), std::invalid_argument);
  EXPECT_THROW(decode("GIF89a, certainly not a PNG"), std::invalid_argument);
  try {
    decode(good.substr(0, good.size() / 2));
    FAIL() << "a truncated PNG decoded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PNG"), std::string::npos) << e.what();
  }
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x5a);
  EXPECT_THROW(decode(flipped), std::invalid_argument);  // the chunk's CRC no longer matches
}

TEST(Png, FilesAreWrittenWholeAndErrorsNameThePath) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("reach_png_" + std::to_string(::getpid()));
  const std::string path = (dir / "a.png").string();
  writeFile(path, gradient(8, 3));
  EXPECT_EQ(readFile(path).rgb, gradient(8, 3).rgb);
  std::ofstream(dir / "b.png") << "not an image";
  try {
    readFile((dir / "b.png").string());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("b.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW(readFile((dir / "missing.png").string()), std::runtime_error);
  std::filesystem::remove_all(dir);
}

std::uint32_t crc32(std::string_view bytes) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

// A PNG whose header claims width x height (its CRC made good again): what a decompression
// bomb looks like to the decoder before any pixel is read.
std::string claiming(std::uint32_t width, std::uint32_t height) {
  std::string bytes = encode(gradient(1, 1));
  const auto put = [&](std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>(v >> (24 - 8 * i));
  };
  put(16, width);  // signature (8), IHDR length (4) and type (4), then width and height
  put(20, height);
  put(29, crc32(std::string_view(bytes).substr(12, 17)));
  return bytes;
}

void expectRefused(const std::function<void()>& read, const std::string& words) {
  try {
    read();
    ADD_FAILURE() << "read (expected: " << words << ")";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(Png, SizesThatWouldAllocateTooMuchAreRefusedBeforeDecoding) {
  // 8192 x 8192 is within the side limit but would take 192 MiB.
  expectRefused([] { decode(claiming(8192, 8192)); }, "more than 16777216 pixels");
  expectRefused([] { decode(claiming(16385, 1)); }, "out of range");
  expectRefused([] { decode(claiming(0, 5)); }, "");
  // 16384 x 1024 is as many pixels as 4096 x 4096: a wide frame still passes the size check
  // (and then fails for want of pixel data).
  expectRefused([] { decode(claiming(16384, 1024)); }, "damaged PNG");
}

TEST(Png, ReadFileRefusesFoldersAndHugeFilesWithoutReadingThem) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("reach_png_limits_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "folder.png");
  expectRefused([&] { readFile((dir / "folder.png").string()); }, "not a regular file");
  const auto huge = dir / "huge.png";
  std::ofstream(huge) << "x";
  std::filesystem::resize_file(huge, (std::uintmax_t{64} << 20) + 1);  // sparse: no disk used
  expectRefused([&] { readFile(huge.string()); }, "over the 64 MiB");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace reach::png
