// The CPU rasteriser against the OpenGL renderer on the same scenes: the same pixels (up to
// rounding of the shading and ties on edges), the same depth, and the properties the camera
// promises (the target where the camera maths projects it) without any EGL.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "reach/common/rng.h"
#include "test_scene.h"

namespace reach::render::testing {
namespace {

TEST(CpuRenderer, DrawsWhatOpenGlDraws) {
  auto cpu = Renderer::create(Renderer::Backend::kCpu);
  EXPECT_EQ(cpu->description(), "cpu rasteriser");
  Rng rng(17);
  for (const CameraParams& camera : {CameraParams{}, obliqueCamera(160, 100)}) {
    for (int k = 0; k < 5; ++k) {
      const auto shapes = randomScene(rng);
      const Image gl = sharedRenderer().render(shapes, camera, true);
      const Image mine = cpu->render(shapes, camera, true);
      ASSERT_EQ(mine.rgb.size(), gl.rgb.size());
      int differing = 0, depth_off = 0;
      for (std::size_t p = 0; p < gl.depth.size(); ++p) {
        bool differs = false;
        for (int c = 0; c < 3; ++c)
          differs |= std::abs(gl.rgb[3 * p + c] - mine.rgb[3 * p + c]) > 2;
        differing += differs;
        const bool both = std::isfinite(gl.depth[p]) && std::isfinite(mine.depth[p]);
        if (both && !differs) depth_off += std::abs(gl.depth[p] - mine.depth[p]) > 1e-3;
        if (!both)
          depth_off += std::isfinite(gl.depth[p]) != std::isfinite(mine.depth[p]) && !differs;
      }
      // Ties on edges and shading rounding: a few pixels along the outlines, no more.
      EXPECT_LT(differing, static_cast<int>(gl.depth.size() / 100)) << "scene " << k;
      EXPECT_EQ(depth_off, 0) << "scene " << k;
    }
  }
}

TEST(CpuRenderer, TargetLandsWhereTheCameraProjectsIt) {
  auto cpu = Renderer::create(Renderer::Backend::kCpu);
  const CameraParams camera;
  for (auto [x, y] : {std::pair{0.3, -0.2}, {-0.35, 0.05}, {0.0, 0.0}}) {
    const std::vector<sim::PosedShape> shapes = {table(), target(x, y)};
    const Image im = cpu->render(shapes, camera, false);
    EXPECT_TRUE(im.depth.empty());
    const auto blob = findBlob(im, isBlue);
    ASSERT_TRUE(blob.has_value());
    const auto cap = project(intrinsicsFor(camera), worldFromCamera(camera),
                             {x, y, kTargetCentreZ + 0.5 * kTargetLength});
    ASSERT_TRUE(cap.has_value());
    EXPECT_NEAR(blob->centre.x(), cap->x(), 2.0);  // the side shows beside the cap
    EXPECT_NEAR(blob->centre.y(), cap->y(), 2.0);
  }
}

// The table top runs from behind the camera to in front of it: its triangles cross the near
// plane and must be clipped there, not projected through the camera.
TEST(CpuRenderer, GeometryBehindTheCameraIsClippedNotWrapped) {
  auto cpu = Renderer::create(Renderer::Backend::kCpu);
  CameraParams camera;
  camera.eye = {0, 0, 1.15};
  camera.look_at = {1, 0, 1.0};
  camera.up = {0, 0, 1};
  const std::vector<sim::PosedShape> shapes = {table()};
  const Image gl = sharedRenderer().render(shapes, camera, false);
  const Image mine = cpu->render(shapes, camera, false);
  const auto lit = [](const Image& im) {
    int n = 0;
    for (std::size_t p = 0; p + 2 < im.rgb.size(); p += 3) n += im.rgb[p] != im.rgb[p + 2];
    return n;  // the grey background has R == B, the brown table not
  };
  EXPECT_GT(lit(gl), 1000);
  EXPECT_NEAR(lit(mine), lit(gl), 0.01 * lit(gl));
}

}  // namespace
}  // namespace reach::render::testing
