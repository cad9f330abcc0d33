// The GL matrices reproduce reach::project() to floating-point accuracy; no context needed.
#include "gl_projection.h"

#include <gtest/gtest.h>

#include "reach/common/rng.h"

namespace reach::render {
namespace {

// Clip -> window coordinates with the row flip the renderer applies on readback.
Eigen::Vector3d toPixel(const Eigen::Vector4d& clip, int width, int height) {
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  return {0.5 * (ndc.x() + 1.0) * width, height - 0.5 * (ndc.y() + 1.0) * height,
          0.5 * (ndc.z() + 1.0)};
}

TEST(GlProjection, MatchesPinholeProjectionForOffCentrePoses) {
  CameraParams c;
  c.width = 640;
  c.height = 480;
  c.fov_y = 0.9;
  c.eye = {1.5, -0.7, 2.2};
  c.look_at = {0.1, 0.2, 1.0};
  c.up = {0, 0, 1};
  const Intrinsics k = intrinsicsFor(c);
  const Eigen::Isometry3d world_from_cam = worldFromCamera(c);
  const Eigen::Matrix4d clip_from_world =
      glProjection(k, c.width, c.height, c.near_plane, c.far_plane) * glView(world_from_cam);
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d w(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(0.9, 1.4));
    const auto uv = project(k, world_from_cam, w);
    ASSERT_TRUE(uv.has_value());
    const Eigen::Vector3d px = toPixel(clip_from_world * w.homogeneous(), c.width, c.height);
    EXPECT_NEAR(px.x(), uv->x(), 1e-9);
    EXPECT_NEAR(px.y(), uv->y(), 1e-9);
    const double axial = (world_from_cam.inverse() * w).z();
    EXPECT_NEAR(linearDepth(static_cast<float>(px.z()), c.near_plane, c.far_plane), axial, 1e-4);
  }
}

TEST(GlProjection, OffCentrePrincipalPointShiftsImage) {
  Intrinsics k{100, 100, 30, 20};
  const Eigen::Matrix4d p = glProjection(k, 80, 60, 0.1, 10);
  // The optical axis (0, 0, -1) in GL eye space must land on (cx, cy).
  const Eigen::Vector3d px = toPixel(p * Eigen::Vector4d(0, 0, -2, 1), 80, 60);
  EXPECT_NEAR(px.x(), 30, 1e-12);
  EXPECT_NEAR(px.y(), 20, 1e-12);
}

TEST(GlProjection, LinearDepthEndpoints) {
  EXPECT_NEAR(linearDepth(0.0f, 0.05f, 10.0f), 0.05f, 1e-6);
  EXPECT_TRUE(std::isinf(linearDepth(1.0f, 0.05f, 10.0f)));
}

}  // namespace
}  // namespace reach::render
