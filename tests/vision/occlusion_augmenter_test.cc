// Occlusion augmentation: the arm it draws is the arm it was given, shifted, and the visible
// share it reports is the share of the cylinder's outline that the arm left uncovered; drawn
// behind, the arm leaves the whole cylinder in sight.
#include "reach/vision/occlusion_augmenter.h"

#include <gtest/gtest.h>

#include <vector>

namespace reach::vision {
namespace {

constexpr int kSize = 120;
constexpr std::uint8_t kTable[3] = {140, 95, 60}, kArm[3] = {90, 90, 92}, kBlue[3] = {0, 0, 200};

std::vector<std::uint8_t> filled(const std::uint8_t* rgb) {
  std::vector<std::uint8_t> f(kSize * kSize * 3);
  for (int i = 0; i < kSize * kSize; ++i) std::copy(rgb, rgb + 3, f.begin() + 3 * i);
  return f;
}

bool is(const std::uint8_t* p, const std::uint8_t* rgb) {
  return p[0] == rgb[0] && p[1] == rgb[1] && p[2] == rgb[2];
}

TEST(OcclusionAugmenter, ReportsTheShareOfTheOutlineLeftVisible) {
  const CameraView view = viewOf(CameraParams{});
  const CylinderGeometry g;
  const CylinderPose pose = uprightAt(g, 0.1, -0.05);
  ConvexPolygon outline;
  SilhouetteProjector projector;
  ASSERT_TRUE(projector.project(view, g, pose, &outline));
  // A frame with the cylinder's outline in blue, and an arm: a diagonal grey band.
  std::vector<std::uint8_t> frame = filled(kTable), arm = filled(kTable);
  int inside = 0;
  for (int v = 0; v < kSize; ++v) {
    for (int u = 0; u < kSize; ++u) {
      if (outline.signedDistance(Eigen::Vector2d(u + 0.5, v + 0.5)) < 0) {
        std::copy(kBlue, kBlue + 3, frame.begin() + 3 * (v * kSize + u));
        ++inside;
      }
      if (std::abs(u - v) < 5) std::copy(kArm, kArm + 3, arm.begin() + 3 * (v * kSize + u));
    }
  }
  ASSERT_GT(inside, 30);
  OcclusionAugmenter augmenter(view, g);
  std::vector<std::uint8_t> out(frame.size());
  Rng rng(7);
  EXPECT_EQ(augmenter.apply(frame.data(), pose, rng, out.data()), -1.0) << "no arm to draw";
  augmenter.addArm(arm.data());
  ASSERT_EQ(augmenter.arms(), 1u);
  int drawn = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const double visible = augmenter.apply(frame.data(), pose, rng, out.data());
    if (visible < 0) continue;
    ++drawn;
    int blue = 0, grey = 0;
    for (int i = 0; i < kSize * kSize; ++i) {
      const std::uint8_t* p = &out[3 * i];
      blue += is(p, kBlue);
      grey += is(p, kArm);
      ASSERT_TRUE(is(p, kBlue) || is(p, kArm) || is(p, kTable));
    }
    EXPECT_NEAR(visible, static_cast<double>(blue) / inside, 1e-12);
    EXPECT_GE(visible, 0.1);
    EXPECT_LE(visible, 0.9);
    EXPECT_GT(grey, 100) << "the band, shifted, crosses the frame";
  }
  EXPECT_GT(drawn, 40);
  // Behind the cylinder: the arm around it, every pixel of the outline still blue.
  drawn = 0;
  for (int trial = 0; trial < 50; ++trial) {
    if (augmenter.apply(frame.data(), pose, rng, out.data(), true) < 0) continue;
    ++drawn;
    int blue = 0, grey = 0;
    for (int i = 0; i < kSize * kSize; ++i) {
      blue += is(&out[3 * i], kBlue);
      grey += is(&out[3 * i], kArm);
    }
    EXPECT_EQ(blue, inside);
    EXPECT_GT(grey, 100);
  }
  EXPECT_GT(drawn, 40);
}

TEST(OcclusionAugmenter, IgnoresFramesWithoutAnArm) {
  OcclusionAugmenter augmenter(viewOf(CameraParams{}), CylinderGeometry{});
  const std::vector<std::uint8_t> table = filled(kTable);
  augmenter.addArm(table.data());
  EXPECT_EQ(augmenter.arms(), 0u);
}

}  // namespace
}  // namespace reach::vision
