// The libpng codec: lossless round trips and a clear error for bytes that are not a PNG.
#include "reach/common/png.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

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

}  // namespace
}  // namespace reach::png
