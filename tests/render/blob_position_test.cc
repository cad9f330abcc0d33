// The target's blob in the default top view lands where reach::project() says, over the
// whole spawn region: the property the image pipeline (pixel -> table) relies on.
#include <gtest/gtest.h>

#include <iostream>
#include <vector>

#include "reach/common/camera.h"
#include "reach/common/rng.h"
#include "test_scene.h"

namespace reach::render::testing {
namespace {

TEST(BlobPosition, TargetBlobCentreMatchesProjectionAcrossSpawnRegion) {
  Renderer& renderer = sharedRenderer();
  const CameraParams camera;  // top view: (0, 0, 3), 120 x 120, fov 0.52
  const Intrinsics k = intrinsicsFor(camera);
  const Eigen::Isometry3d world_from_cam = worldFromCamera(camera);
  Rng rng(20240601);
  constexpr int kTargets = 150;
  std::vector<sim::PosedShape> scene = {table(), target(0, 0)};
  Image image;
  double max_err = 0.0, sum_err = 0.0;
  for (int i = 0; i < kTargets; ++i) {
    const double x = rng.uniform(-0.44, 0.48);
    const double y = rng.uniform(-0.48, 0.44);
    scene[1] = target(x, y);
    renderer.renderInto(scene, camera, false, image);
    const auto blob = findBlob(image, isBlue);
    ASSERT_TRUE(blob.has_value()) << "no blue pixels for target at " << x << ", " << y;
    const Eigen::Vector2d expected = *project(k, world_from_cam, {x, y, kTargetCentreZ});
    const double err = (blob->centre - expected).norm();
    EXPECT_LT(err, 2.0) << "target (" << x << ", " << y << ") blob " << blob->centre.transpose()
                        << " expected " << expected.transpose();
    // A 2.75 cm radius at ~1.9 m is ~3.3 px: the blob must be a disc, not a speck.
    EXPECT_GT(blob->pixels, 25);
    max_err = std::max(max_err, err);
    sum_err += err;
  }
  std::cout << "blob centre error over " << kTargets << " targets: max " << max_err << " px, mean "
            << sum_err / kTargets << " px\n";
  RecordProperty("max_error_px", std::to_string(max_err));
  RecordProperty("mean_error_px", std::to_string(sum_err / kTargets));
}

TEST(BlobPosition, TargetTopIsClearlyBlue) {
  const CameraParams camera;
  const std::vector<sim::PosedShape> scene = {table(), target(0.1, -0.2)};
  const Image image = sharedRenderer().render(scene, camera, false);
  const Eigen::Vector2d uv =
      *project(intrinsicsFor(camera), worldFromCamera(camera), {0.1, -0.2, kTargetCentreZ});
  const std::size_t i =
      (static_cast<std::size_t>(uv.y()) * image.width + static_cast<std::size_t>(uv.x())) * 3;
  EXPECT_GT(image.rgb[i + 2], 180);
  EXPECT_LT(image.rgb[i + 0], 60);
  EXPECT_LT(image.rgb[i + 1], 60);
}

}  // namespace
}  // namespace reach::render::testing
