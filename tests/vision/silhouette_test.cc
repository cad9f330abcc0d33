// The projected outline of a cylinder against closed-form cases, and the polygon maths.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "reach/vision/cylinder_silhouette.h"

namespace reach::vision {
namespace {

// The scene's top view: 120 x 120, fov 0.52, 3 m above the origin, image up = +x.
CameraView topView() {
  CameraParams p;
  return viewOf(p);
}

TEST(Silhouette, UprightUnderTheCameraIsTheCapsCircle) {
  const CameraView view = topView();
  const CylinderGeometry g;
  SilhouetteProjector projector(64);
  ConvexPolygon outline, cap;
  const CylinderPose pose = uprightAt(g, 0.0, 0.0);
  ASSERT_TRUE(projector.project(view, g, pose, &outline));
  ASSERT_TRUE(projector.projectEnd(view, g, pose, 0.5, &cap));
  // Straight below the camera the cap hides the side: the outline is the cap's circle,
  // radius f r / (camera height - cap height).
  const double radius =
      view.intrinsics.fy * g.radius / (3.0 - (g.uprightCentreZ() + 0.5 * g.length));
  const double polygon_area = 0.5 * 64 * radius * radius * std::sin(2 * std::numbers::pi / 64);
  EXPECT_NEAR(outline.area(), polygon_area, 1e-6);
  EXPECT_NEAR(cap.area(), polygon_area, 1e-6);
  EXPECT_NEAR(outline.signedDistance({60, 60}), -radius, 0.01 * radius);
  EXPECT_NEAR(outline.signedDistance({60 + radius + 1, 60}), 1.0, 0.02);
}

TEST(Silhouette, UprightOffCentreShowsItsSideAwayFromTheImageCentre) {
  const CameraView view = topView();
  const CylinderGeometry g;
  SilhouetteProjector projector;
  ConvexPolygon outline, cap;
  const CylinderPose pose = uprightAt(g, 0.4, 0.0);  // image row ~ 60 - 0.4 f / depth
  ASSERT_TRUE(projector.project(view, g, pose, &outline));
  ASSERT_TRUE(projector.projectEnd(view, g, pose, 0.5, &cap));
  EXPECT_GT(outline.area(), 1.2 * cap.area());
  // The side (the foot) lies nearer the image centre than the cap: the outline reaches
  // further toward row 60 than the cap does, and no further outward.
  EXPECT_GT(outline.upper().y(), cap.upper().y() + 1.0);
  EXPECT_NEAR(outline.lower().y(), cap.lower().y(), 1e-9);
}

TEST(Silhouette, LyingCylinderIsLongAlongItsAxis) {
  const CameraView view = topView();
  const CylinderGeometry g;
  SilhouetteProjector projector;
  ConvexPolygon outline;
  ASSERT_TRUE(projector.project(view, g, lyingAt(g, 0.0, 0.0, 0.0), &outline));  // axis +x = up
  const Eigen::Vector2d size = outline.upper() - outline.lower();
  const double depth = 3.0 - g.lyingCentreZ();
  EXPECT_NEAR(size.y(), view.intrinsics.fy * g.length / depth, 1.0);  // along the axis
  EXPECT_NEAR(size.x(), view.intrinsics.fx * 2 * g.radius / (depth - g.radius), 0.5);
}

TEST(Silhouette, HullOfPointsKeepsOnlyTheCornersCounterClockwise) {
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}, {1, 0}, {0.5, 1.5}};
  ConvexPolygon p;
  p.assignHull(pts);
  EXPECT_EQ(p.vertices().size(), 4u);
  EXPECT_DOUBLE_EQ(p.area(), 4.0);
  EXPECT_DOUBLE_EQ(p.perimeter(), 8.0);
  EXPECT_DOUBLE_EQ(p.signedDistance({1, 1}), -1.0);
  EXPECT_DOUBLE_EQ(p.signedDistance({3, 1}), 1.0);
  Eigen::Vector2d n;
  EXPECT_DOUBLE_EQ(p.signedDistance({1, 1.8}, &n), -0.2);
  EXPECT_TRUE(n.isApprox(Eigen::Vector2d(0, 1)));
}

TEST(Silhouette, BehindTheCameraThereIsNoOutline) {
  const CameraView view = topView();
  const CylinderGeometry g;
  SilhouetteProjector projector;
  ConvexPolygon outline;
  EXPECT_FALSE(projector.project(view, g, {{0, 0, 3.5}, Eigen::Vector3d::UnitZ()}, &outline));
}

}  // namespace
}  // namespace reach::vision
