// Cameras other than the default top view: non-square sizes and oblique poses.
#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "reach/common/camera.h"
#include "test_scene.h"

namespace reach::render::testing {
namespace {

TEST(CameraPose, SideViewBoxBoundsMatchProjectedCorners) {
  CameraParams camera;
  camera.width = 640;
  camera.height = 480;
  camera.fov_y = 0.8;
  camera.eye = {2.0, 0.3, 1.3};
  camera.look_at = {0, 0, 1.1};
  camera.up = {0, 0, 1};
  const Eigen::Vector3d centre(0.1, -0.2, 1.2), size(0.12, 0.08, 0.1);
  const std::vector<sim::PosedShape> scene = {table(), box(centre, size, {0.9f, 0.1f, 0.1f, 1})};
  const Image image = sharedRenderer().render(scene, camera, false);
  ASSERT_EQ(image.width, 640);
  ASSERT_EQ(image.height, 480);
  const auto blob = findBlob(image, isRed);
  ASSERT_TRUE(blob.has_value());

  const Intrinsics k = intrinsicsFor(camera);
  const Eigen::Isometry3d world_from_cam = worldFromCamera(camera);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = Eigen::Vector2d::Constant(-1e9);
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d sign(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
    const auto uv = project(k, world_from_cam, centre + 0.5 * sign.cwiseProduct(size));
    ASSERT_TRUE(uv.has_value());
    lo = lo.cwiseMin(*uv);
    hi = hi.cwiseMax(*uv);
  }
  // A box's silhouette is the hull of its projected corners; rasterisation snaps to pixels.
  EXPECT_LT((blob->min_corner - lo).cwiseAbs().maxCoeff(), 1.0)
      << blob->min_corner.transpose() << " vs " << lo.transpose();
  EXPECT_LT((blob->max_corner - hi).cwiseAbs().maxCoeff(), 1.0)
      << blob->max_corner.transpose() << " vs " << hi.transpose();
}

TEST(CameraPose, ObliqueVgaViewShowsTableAndTarget) {
  CameraParams camera;  // the original's second camera position
  camera.width = 640;
  camera.height = 480;
  camera.fov_y = 1.047;
  camera.eye = {0, -1.5, 3};
  camera.look_at = {0, 0, 1.06};
  camera.up = {0, 0, 1};
  const std::vector<sim::PosedShape> scene = {table(), target(0.2, 0.1)};
  const Image image = sharedRenderer().render(scene, camera, false);
  ASSERT_EQ(image.rgb.size(), static_cast<std::size_t>(640 * 480 * 3));
  const auto blob = findBlob(image, isBlue);
  ASSERT_TRUE(blob.has_value());
  const Eigen::Vector2d expected =
      *project(intrinsicsFor(camera), worldFromCamera(camera), {0.2, 0.1, kTargetCentreZ});
  EXPECT_LT((blob->centre - expected).norm(), 3.0);
  // The table fills the image centre (brown: red over green over blue).
  const std::size_t mid = (240 * 640 + 320) * 3;
  EXPECT_GT(image.rgb[mid], image.rgb[mid + 1]);
  EXPECT_GT(image.rgb[mid + 1], image.rgb[mid + 2]);
}

TEST(CameraPose, CapsuleAndSphereRender) {
  CameraParams camera;
  sim::PosedShape capsule;
  capsule.shape.type = sim::Shape::Type::kCapsule;
  capsule.shape.size = {0.04, 0.3, 0};
  capsule.shape.rgba = {0.9f, 0.1f, 0.1f, 1};
  // Lying along world x: its caps extend the silhouette by one radius at each end.
  capsule.pose = Eigen::Translation3d(0, 0, 1.2) *
                 Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY());
  const std::vector<sim::PosedShape> scene = {capsule};
  const Image image = sharedRenderer().render(scene, camera, false);
  const auto blob = findBlob(image, isRed);
  ASSERT_TRUE(blob.has_value());
  const Intrinsics k = intrinsicsFor(camera);
  const Eigen::Isometry3d t = worldFromCamera(camera);
  // Image rows run along world -x: the extreme rows are the caps' tips at x = +-0.19.
  const double tip_row_top = project(k, t, {0.19, 0, 1.2})->y();
  const double tip_row_bottom = project(k, t, {-0.19, 0, 1.2})->y();
  EXPECT_NEAR(blob->min_corner.y(), tip_row_top, 1.5);
  EXPECT_NEAR(blob->max_corner.y(), tip_row_bottom, 1.5);
}

}  // namespace
}  // namespace reach::render::testing
