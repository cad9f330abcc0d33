#pragma once
// Triangle coverage at pixel centres for the CPU renderers (the camera image and the shadow
// map): the same coverage rules as GL, so edges fall on the same pixels.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

namespace reach::render {

// Twice the signed area of (a, b, p): which side of a->b the point p lies on.
inline double edge(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

// A pixel centre exactly on an edge shared by two triangles belongs to one of them only (the
// top-left rule; with positive area in image axes, v down).
inline bool ownsTies(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  return d.y() < 0 || (d.y() == 0 && d.x() > 0);
}

// Calls fn(row, col, w) for every pixel of a width x height image whose centre (col + 0.5,
// row + 0.5) the triangle p covers; p in image axes (v down) with area = edge(p0, p1, p2) > 0;
// w[i] is the edge function opposite vertex i (w / area: the barycentrics).
template <class Fn>
void forEachCoveredPixel(const std::array<Eigen::Vector2d, 3>& p, int width, int height, Fn&& fn) {
  const Eigen::Vector2d lo = p[0].cwiseMin(p[1]).cwiseMin(p[2]);
  const Eigen::Vector2d hi = p[0].cwiseMax(p[1]).cwiseMax(p[2]);
  const int c0 = std::max(0, static_cast<int>(std::ceil(lo.x() - 0.5)));
  const int c1 = std::min(width - 1, static_cast<int>(std::floor(hi.x() - 0.5)));
  const int r0 = std::max(0, static_cast<int>(std::ceil(lo.y() - 0.5)));
  const int r1 = std::min(height - 1, static_cast<int>(std::floor(hi.y() - 0.5)));
  if (c0 > c1 || r0 > r1) return;
  const std::array<bool, 3> ties = {ownsTies(p[1], p[2]), ownsTies(p[2], p[0]),
                                    ownsTies(p[0], p[1])};
  // The edge functions are affine in the pixel centre: one step per column, so each row's
  // covered span follows from where each of them changes sign.
  std::array<double, 3> step;
  for (int i = 0; i < 3; ++i) step[i] = -(p[(i + 2) % 3].y() - p[(i + 1) % 3].y());
  for (int r = r0; r <= r1; ++r) {
    const Eigen::Vector2d q(c0 + 0.5, r + 0.5);
    std::array<double, 3> w = {edge(p[1], p[2], q), edge(p[2], p[0], q), edge(p[0], p[1], q)};
    double lo_c = c0, hi_c = c1;
    for (int i = 0; i < 3; ++i) {
      if (step[i] > 0) lo_c = std::max(lo_c, c0 + std::floor(-w[i] / step[i]));
      if (step[i] < 0) hi_c = std::min(hi_c, c0 + std::ceil(-w[i] / step[i]));
      if (step[i] == 0 && w[i] < 0) hi_c = lo_c - 1;
    }
    if (lo_c > hi_c) continue;
    const int first = static_cast<int>(lo_c);
    for (int i = 0; i < 3; ++i) w[i] += step[i] * (first - c0);
    for (int c = first; c <= static_cast<int>(hi_c);
         ++c, w[0] += step[0], w[1] += step[1], w[2] += step[2]) {
      bool inside = true;
      for (int i = 0; i < 3 && inside; ++i) inside = w[i] > 0 || (w[i] == 0 && ties[i]);
      if (inside) fn(r, c, w);
    }
  }
}

}  // namespace reach::render
