#include "reach/common/camera.h"

#include <cmath>
#include <stdexcept>

namespace reach {

Intrinsics intrinsicsFor(const CameraParams& p) {
  Intrinsics k;
  k.fy = 0.5 * p.height / std::tan(0.5 * p.fov_y);
  k.fx = k.fy;
  k.cx = 0.5 * p.width;
  k.cy = 0.5 * p.height;
  return k;
}

Eigen::Isometry3d worldFromCamera(const CameraParams& p) {
  const Eigen::Vector3d forward = p.look_at - p.eye;
  if (forward.norm() < 1e-9) throw std::invalid_argument("camera eye and look_at coincide");
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d x = z.cross(p.up);  // right = forward x up
  if (x.norm() < 1e-9) throw std::invalid_argument("camera up is parallel to the view direction");
  const Eigen::Vector3d xn = x.normalized();
  const Eigen::Vector3d y = z.cross(xn);  // down
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = xn;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = p.eye;
  return t;
}

std::optional<Eigen::Vector2d> project(const Intrinsics& k, const Eigen::Isometry3d& world_from_cam,
                                       const Eigen::Vector3d& world_point) {
  const Eigen::Vector3d c = world_from_cam.inverse() * world_point;
  if (c.z() <= 1e-9) return std::nullopt;
  return Eigen::Vector2d(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
}

std::optional<Eigen::Vector3d> unprojectToPlane(const Intrinsics& k,
                                                const Eigen::Isometry3d& world_from_cam,
                                                const Eigen::Vector2d& uv, double plane_z) {
  const Eigen::Vector3d dir_cam((uv.x() - k.cx) / k.fx, (uv.y() - k.cy) / k.fy, 1.0);
  const Eigen::Vector3d dir = world_from_cam.linear() * dir_cam;
  const Eigen::Vector3d origin = world_from_cam.translation();
  if (std::abs(dir.z()) < 1e-12) return std::nullopt;
  const double t = (plane_z - origin.z()) / dir.z();
  if (t <= 0) return std::nullopt;
  return origin + t * dir;
}

}  // namespace reach
