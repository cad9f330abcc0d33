#include "reach/vision/occlusion_augmenter.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace reach::vision {
namespace {

// The arm's links and hand are grey; the table is brown and the cylinder blue.
constexpr int kMaxGreySaturation = 40;
constexpr int kMinArmPixels = 50;
constexpr int kTries = 12;
constexpr double kMinCovered = 0.1, kMaxCovered = 0.9;

bool grey(const std::uint8_t* p) {
  return std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) < kMaxGreySaturation;
}

}  // namespace

OcclusionAugmenter::OcclusionAugmenter(const CameraView& view, const CylinderGeometry& geometry)
    : view_(view),
      geometry_(geometry),
      in_outline_(static_cast<std::size_t>(view.width) * view.height, 0) {}

void OcclusionAugmenter::addArm(const std::uint8_t* rgb) {
  Arm arm{rgb, std::vector<std::uint8_t>(static_cast<std::size_t>(view_.width) * view_.height), {}};
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(arm.mask.size()); ++i) {
    if (grey(rgb + 3 * i)) {
      arm.mask[i] = 1;
      arm.pixels.push_back(i);
    }
  }
  if (static_cast<int>(arm.pixels.size()) >= kMinArmPixels) arms_.push_back(std::move(arm));
}

double OcclusionAugmenter::apply(const std::uint8_t* rgb, const CylinderPose& pose, Rng& rng,
                                 std::uint8_t* out, bool behind) {
  if (arms_.empty() || !projector_.project(view_, geometry_, pose, &outline_)) return -1;
  const int w = view_.width, h = view_.height;
  inside_.clear();
  const int u0 = std::max(0, static_cast<int>(std::floor(outline_.lower().x())));
  const int v0 = std::max(0, static_cast<int>(std::floor(outline_.lower().y())));
  const int u1 = std::min(w - 1, static_cast<int>(std::ceil(outline_.upper().x())));
  const int v1 = std::min(h - 1, static_cast<int>(std::ceil(outline_.upper().y())));
  for (int v = v0; v <= v1; ++v) {
    for (int u = u0; u <= u1; ++u) {
      if (outline_.signedDistance(Eigen::Vector2d(u + 0.5, v + 0.5)) < 0) {
        inside_.push_back(v * w + u);
      }
    }
  }
  if (inside_.empty()) return -1;
  for (int attempt = 0; attempt < kTries; ++attempt) {
    const Arm& arm = arms_[rng.below(arms_.size())];
    // Shift a random arm pixel onto a random cylinder pixel, give or take a few pixels.
    const std::int32_t a = arm.pixels[rng.below(arm.pixels.size())];
    const std::int32_t s = inside_[rng.below(inside_.size())];
    const int du = s % w - a % w + static_cast<int>(rng.below(7)) - 3;
    const int dv = s / w - a / w + static_cast<int>(rng.below(7)) - 3;
    int covered = 0;
    for (std::int32_t p : inside_) {
      const int u = p % w - du, v = p / w - dv;
      covered += u >= 0 && v >= 0 && u < w && v < h && arm.mask[v * w + u];
    }
    const double share = static_cast<double>(covered) / static_cast<double>(inside_.size());
    if (share < kMinCovered || (!behind && share > kMaxCovered)) continue;
    std::memcpy(out, rgb, static_cast<std::size_t>(w) * h * 3);
    for (std::int32_t p : inside_) in_outline_[p] = behind;
    for (std::int32_t q : arm.pixels) {
      const int u = q % w + du, v = q / w + dv;
      if (u < 0 || v < 0 || u >= w || v >= h || in_outline_[v * w + u]) continue;
      std::memcpy(out + 3 * (v * w + u), arm.rgb + 3 * q, 3);
    }
    for (std::int32_t p : inside_) in_outline_[p] = 0;
    return behind ? 1.0 : 1.0 - share;
  }
  return -1;
}

}  // namespace reach::vision
