#pragma once
// GL matrices that reproduce the OpenCV pinhole model of reach/common/camera.h exactly, so
// that a world point lands in the pixel that reach::project() names.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>

#include "reach/common/camera.h"

namespace reach::render {

// Clip-from-GL-eye. Maps OpenCV pixel (u, v) (v down, origin at the image's top-left corner)
// to the window position whose rows, read back and flipped, put row 0 at the top.
Eigen::Matrix4d glProjection(const Intrinsics& k, int width, int height, double near_plane,
                             double far_plane);
// GL-eye-from-world: OpenCV camera axes (X right, Y down, Z forward) turned into GL's
// (x right, y up, looking down -z).
Eigen::Matrix4d glView(const Eigen::Isometry3d& world_from_cam);

// Window depth in [0, 1] -> distance along the optical axis; +inf at the far plane.
inline float linearDepth(float window_depth, float near_plane, float far_plane) {
  if (window_depth >= 1.0f) return std::numeric_limits<float>::infinity();
  const float z_ndc = 2.0f * window_depth - 1.0f;
  return 2.0f * far_plane * near_plane /
         (far_plane + near_plane - z_ndc * (far_plane - near_plane));
}

}  // namespace reach::render
