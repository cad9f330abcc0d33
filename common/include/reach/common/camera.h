#pragma once
// Pinhole camera maths shared by the renderer, the service and clients (pixel -> table).
// OpenCV convention: camera X right, Y down, Z forward; pixel (col, row) has its centre
// at (u, v) = (col + 0.5, row + 0.5).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

namespace reach {

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

struct CameraParams {
  int width = 120;
  int height = 120;
  double fov_y = 0.52;  // vertical field of view, rad
  Eigen::Vector3d eye{0, 0, 3};
  Eigen::Vector3d look_at{0, 0, 0};
  Eigen::Vector3d up{1, 0, 0};  // image "up" direction in the world
  double near_plane = 0.05;
  double far_plane = 10.0;
};

// Square pixels; fov_y spans the image height.
Intrinsics intrinsicsFor(const CameraParams& p);
// world_from_camera (OpenCV axes). Throws std::invalid_argument if eye == look_at or up is
// parallel to the viewing direction.
Eigen::Isometry3d worldFromCamera(const CameraParams& p);
// Pixel coordinates (u, v) of a world point; nullopt behind the camera.
std::optional<Eigen::Vector2d> project(const Intrinsics& k, const Eigen::Isometry3d& world_from_cam,
                                       const Eigen::Vector3d& world_point);
// Where the ray through pixel (u, v) meets the horizontal plane z = plane_z.
std::optional<Eigen::Vector3d> unprojectToPlane(const Intrinsics& k,
                                                const Eigen::Isometry3d& world_from_cam,
                                                const Eigen::Vector2d& uv, double plane_z);

}  // namespace reach
