#include "reach/render/png_codec.h"

#include <stdexcept>

#include "reach/common/png.h"

namespace reach::render {

std::string encodePng(const Image& image) {
  return png::encode(image.width, image.height, image.rgb.data(), image.rgb.size());
}

Image decodePng(const std::string& bytes) {
  png::RgbImage decoded = png::decode(bytes);
  Image image;
  image.width = decoded.width;
  image.height = decoded.height;
  image.rgb = std::move(decoded.rgb);
  return image;
}

}  // namespace reach::render
