#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_scene.h"

namespace reach::render::testing {
namespace {

float depthAt(const Image& image, int col, int row) {
  return image.depth[static_cast<std::size_t>(row) * image.width + col];
}

TEST(Depth, CentreOverBareTableIsEyeHeightAboveTableTop) {
  const CameraParams camera;
  const std::vector<sim::PosedShape> scene = {table()};
  const Image image = sharedRenderer().render(scene, camera, true);
  ASSERT_EQ(image.depth.size(), static_cast<std::size_t>(image.width * image.height));
  EXPECT_NEAR(depthAt(image, 60, 60), 3.0 - kTableTopZ, 0.01);
  // Depth is along the optical axis, so a plane facing the camera reads the same everywhere.
  EXPECT_NEAR(depthAt(image, 2, 117), 3.0 - kTableTopZ, 0.01);
}

TEST(Depth, BackgroundIsInfinite) {
  CameraParams camera;
  camera.eye = {0, 0, 6};  // high enough that the table leaves the corners empty
  const std::vector<sim::PosedShape> scene = {table()};
  const Image image = sharedRenderer().render(scene, camera, true);
  EXPECT_TRUE(std::isinf(depthAt(image, 0, 0)));
  EXPECT_GT(depthAt(image, 0, 0), 0.0f);
  EXPECT_NEAR(depthAt(image, 60, 60), 6.0 - kTableTopZ, 0.01);
}

TEST(Depth, TargetTopIsCloserThanTable) {
  const CameraParams camera;
  const std::vector<sim::PosedShape> scene = {table(), target(0, 0)};
  const Image image = sharedRenderer().render(scene, camera, true);
  EXPECT_NEAR(depthAt(image, 60, 60), 3.0 - (kTargetCentreZ + 0.5 * kTargetLength), 0.01);
}

TEST(Depth, OmittedUnlessRequested) {
  const CameraParams camera;
  const std::vector<sim::PosedShape> scene = {table()};
  Image image = sharedRenderer().render(scene, camera, true);
  sharedRenderer().renderInto(scene, camera, false, image);
  EXPECT_TRUE(image.depth.empty());
  EXPECT_EQ(image.rgb.size(), static_cast<std::size_t>(120 * 120 * 3));
}

}  // namespace
}  // namespace reach::render::testing
