#pragma once
// 8-bit RGB PNG files through libpng: what frames, datasets and pictures are stored as. Kept
// to libpng (not OpenCV's image codecs, whose dependency tree is hundreds of megabytes).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace reach::png {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, top row first, 3 bytes per pixel
};

// Lossless PNG of a width x height RGB buffer (3 * width * height bytes). Throws
// std::invalid_argument when the sizes do not match.
std::string encode(int width, int height, const std::uint8_t* rgb, std::size_t size);
inline std::string encode(const RgbImage& image) {
  return encode(image.width, image.height, image.rgb.data(), image.rgb.size());
}
// Any PNG (grey, palette, alpha, 16 bit are converted to 8-bit RGB). Throws
// std::invalid_argument saying what is wrong when the bytes are not a PNG or are damaged.
RgbImage decode(std::string_view bytes);

// Files: written atomically (reach/common/atomic_file.h); errors name the path.
void writeFile(const std::string& path, const RgbImage& image);
RgbImage readFile(const std::string& path);

}  // namespace reach::png
