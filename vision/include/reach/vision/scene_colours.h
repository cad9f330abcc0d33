#pragma once
// The scene's colours, as the top-view camera renders them (flat shading, no anti-aliasing):
// the cylinder is its only blue thing, the table one brown (137, 99, 62 under the default
// light) and the arm grey (R - B at most 15). A pixel of the table's colour is bare table:
// nothing, the target included, stands there.
#include <algorithm>
#include <cstdint>

namespace reach::vision {

inline constexpr int kDefaultMinBlueExcess = 40;

// p: one RGB pixel.
inline bool targetColoured(const std::uint8_t* p, int min_blue_excess = kDefaultMinBlueExcess) {
  return p[2] - std::max(p[0], p[1]) > min_blue_excess;
}

// Red over blue by 40: the table shows 75, the greys of the arm at most 15.
inline bool tableColoured(const std::uint8_t* p) { return p[0] - p[2] > 40; }

}  // namespace reach::vision
