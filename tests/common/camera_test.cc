#include "reach/common/camera.h"

#include <gtest/gtest.h>

namespace reach {
namespace {

TEST(Camera, TopViewAxesMatchTheOriginalPixelMapping) {
  CameraParams p;  // (0, 0, 3) looking down, image up = +x
  const auto k = intrinsicsFor(p);
  const auto t = worldFromCamera(p);
  // Row grows toward -x, column grows toward -y, as in the original mapping.
  const auto a = *project(k, t, {0.2, 0.0, 1.12});
  const auto b = *project(k, t, {0.0, 0.2, 1.12});
  EXPECT_LT(a.y(), 60.0);
  EXPECT_NEAR(a.x(), 60.0, 1e-9);
  EXPECT_LT(b.x(), 60.0);
  EXPECT_NEAR(b.y(), 60.0, 1e-9);
  EXPECT_NEAR(k.fy, 60.0 / std::tan(0.26), 1e-9);
}

TEST(Camera, UnprojectInvertsProject) {
  CameraParams p;
  p.eye = {0.3, -1.5, 3.0};
  p.look_at = {0.0, 0.0, 1.0};
  p.up = {0, 0, 1};
  p.width = 640;
  p.height = 480;
  const auto k = intrinsicsFor(p);
  const auto t = worldFromCamera(p);
  const Eigen::Vector3d w(0.31, -0.22, 1.12);
  const auto uv = *project(k, t, w);
  const auto back = *unprojectToPlane(k, t, uv, 1.12);
  EXPECT_NEAR((back - w).norm(), 0.0, 1e-9);
}

TEST(Camera, DegeneratePosesAreRejected) {
  CameraParams p;
  p.look_at = p.eye;
  EXPECT_THROW(worldFromCamera(p), std::invalid_argument);
  CameraParams q;
  q.up = {0, 0, 1};
  EXPECT_THROW(worldFromCamera(q), std::invalid_argument);
}

}  // namespace
}  // namespace reach
