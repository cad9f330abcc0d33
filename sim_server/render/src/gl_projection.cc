#include "gl_projection.h"

namespace reach::render {

// With (X, Y, Z) in OpenCV camera axes and (x, y, z) = (X, -Y, -Z) in GL eye axes:
//   x_ndc = 2u/W - 1 = (2fx/W) x/(-z) + (2cx/W - 1)
//   y_ndc = 1 - 2v/H = (2fy/H) y/(-z) + (1 - 2cy/H)   (v grows downwards, GL y upwards)
// so the third-column entries are minus those constants (clip w is -z).
// and GL rasterises pixel centres at half-integers, matching (col + 0.5, row + 0.5).
Eigen::Matrix4d glProjection(const Intrinsics& k, int width, int height, double near_plane,
                             double far_plane) {
  const double w = width;
  const double h = height;
  const double n = near_plane;
  const double f = far_plane;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * k.fx / w;
  p(0, 2) = 1.0 - 2.0 * k.cx / w;
  p(1, 1) = 2.0 * k.fy / h;
  p(1, 2) = 2.0 * k.cy / h - 1.0;
  p(2, 2) = -(f + n) / (f - n);
  p(2, 3) = -2.0 * f * n / (f - n);
  p(3, 2) = -1.0;
  return p;
}

Eigen::Matrix4d glView(const Eigen::Isometry3d& world_from_cam) {
  Eigen::Matrix4d gl_from_cv = Eigen::Matrix4d::Identity();
  gl_from_cv(1, 1) = -1.0;
  gl_from_cv(2, 2) = -1.0;
  return gl_from_cv * world_from_cam.inverse().matrix();
}

}  // namespace reach::render
