#pragma once
// A rendered frame as the service ships it: no GL or OpenCV types, so any layer can hold one.
#include <cstdint>
#include <vector>

namespace reach::render {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, top row first, 3 bytes per pixel
  // Metric depth along the optical axis per pixel (same layout, one float each); +inf where
  // nothing was hit. Empty unless depth was requested.
  std::vector<float> depth;
};

}  // namespace reach::render
