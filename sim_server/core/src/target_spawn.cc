#include "target_spawn.h"

#include <algorithm>
#include <cmath>

#include "reach/sim/sim_error.h"

namespace reach::sim {
namespace {

// Rejection sampling always terminates for a valid scene; the bound only turns a
// degenerate configuration into an error instead of a hang.
constexpr int kMaxDraws = 100000;

double distanceToBase(const SpawnConfig& s, double x, double y) {
  return std::hypot(x - s.base_centre.x(), y - s.base_centre.y());
}

Eigen::Vector3d wholeTable(const SpawnConfig& s, Rng& rng) {
  for (int i = 0; i < kMaxDraws; ++i) {
    const double x = rng.uniform(s.x_min, s.x_max);
    const double y = rng.uniform(s.y_min, s.y_max);
    if (distanceToBase(s, x, y) >= s.base_radius) return {x, y, s.target_z};
  }
  throw SimError(SimError::Code::kInternal, "whole-table spawn region is empty");
}

// Uniform over the area of {y in [half_y_min, half_y_max], r in [r_min, r_max] from the
// base, x within the whole-table x range}: rejection from the bounding box of that set.
Eigen::Vector3d halfTable(const SpawnConfig& s, Rng& rng) {
  const double x0 = std::max(s.x_min, s.base_centre.x() - s.half_r_max);
  const double x1 = std::min(s.x_max, s.base_centre.x() + s.half_r_max);
  const double y0 = std::max(s.half_y_min, s.base_centre.y() - s.half_r_max);
  const double y1 = std::min(s.half_y_max, s.base_centre.y() + s.half_r_max);
  if (x0 < x1 && y0 < y1) {
    for (int i = 0; i < kMaxDraws; ++i) {
      const double x = rng.uniform(x0, x1);
      const double y = rng.uniform(y0, y1);
      const double r = distanceToBase(s, x, y);
      if (r >= s.half_r_min && r <= s.half_r_max) return {x, y, s.target_z};
    }
  }
  throw SimError(SimError::Code::kInternal, "half-table spawn region is empty");
}

}  // namespace

Eigen::Vector3d drawTarget(TargetMode mode, const SceneConfig& scene, Rng& rng) {
  const SpawnConfig& s = scene.spawn;
  switch (mode) {
    case TargetMode::kHalfTable:
      return halfTable(s, rng);
    case TargetMode::kFixed:
      return {s.fixed.x(), s.fixed.y(), s.target_z};
    default:
      return wholeTable(s, rng);
  }
}

}  // namespace reach::sim
