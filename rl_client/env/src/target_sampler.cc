#include "target_sampler.h"

#include <cmath>

namespace reach::agent {

std::optional<TargetRule> parseTargetRule(std::string_view name) {
  if (name == "whole_table") return TargetRule::kWholeTable;
  if (name == "half_table") return TargetRule::kHalfTable;
  if (name == "fixed") return TargetRule::kFixed;
  return std::nullopt;
}

Target TargetSampler::draw(Rng& rng) const {
  switch (rule) {
    case TargetRule::kFixed:
      return {0.45, 0.40, target_z};
    case TargetRule::kHalfTable:
      for (;;) {
        const double x = rng.uniform(base_x - 0.46, base_x + 0.46);
        const double y = rng.uniform(0.0, 0.44);
        const double r = std::hypot(x - base_x, y - base_y);
        if (r >= 0.2 && r <= 0.46) return {x, y, target_z};
      }
    case TargetRule::kWholeTable:
      break;
  }
  for (;;) {
    const double x = rng.uniform(-0.44, 0.48);
    const double y = rng.uniform(-0.48, 0.44);
    if (std::hypot(x - base_x, y - base_y) >= base_radius) return {x, y, target_z};
  }
}

}  // namespace reach::agent
