#pragma once
// PNG encoding of rendered frames (reach/common/png.h, libpng), kept apart from the GL code.
#include <string>

#include "reach/render/image.h"

namespace reach::render {

// Lossless PNG of image.rgb. Throws std::invalid_argument if the buffer does not match the size.
std::string encodePng(const Image& image);
// The inverse (RGB, top row first); throws std::invalid_argument if the bytes are not an image.
Image decodePng(const std::string& png);

}  // namespace reach::render
