#pragma once
// A top-view camera frame as the vision layer sees it: RGB pixels and the camera that took
// them (intrinsics and pose, as the Camera RPC reports them), plus the geometry of the
// target cylinder and the table it stands on. No gRPC, no OpenCV types.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "reach/common/camera.h"

namespace reach::vision {

struct CameraView {
  int width = 0;
  int height = 0;
  Intrinsics intrinsics;  // OpenCV convention, pixel (col, row) centred at (col + .5, row + .5)
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();

  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world) const {
    return reach::project(intrinsics, world_from_camera, world);
  }
  // The point of the horizontal plane z = plane_z seen at pixel coordinates uv.
  std::optional<Eigen::Vector3d> unproject(const Eigen::Vector2d& uv, double plane_z) const {
    return unprojectToPlane(intrinsics, world_from_camera, uv, plane_z);
  }
  // Throws std::invalid_argument naming what is wrong (size, focal length, rotation).
  void validate() const;
};

// The camera of CameraParams (the scene's defaults), as the server computes it.
CameraView viewOf(const CameraParams& params);

// The image of factor x factor block sums of a width x height RGB8 image (row-major; factor
// divides both): store(i, sum) for each of its (width/factor) * (height/factor) * 3 values,
// i in the same RGB8 layout. One loop for every downsampled view of a frame.
template <typename Store>
void forEachBlockSum(const std::uint8_t* rgb, int width, int height, int factor, Store&& store) {
  const int w = width / factor, h = height / factor;
  for (int i = 0; i < h; ++i) {
    for (int j = 0; j < w; ++j) {
      for (int ch = 0; ch < 3; ++ch) {
        int sum = 0;
        for (int y = i * factor; y < (i + 1) * factor; ++y) {
          for (int x = j * factor; x < (j + 1) * factor; ++x) sum += rgb[(y * width + x) * 3 + ch];
        }
        store((i * w + j) * 3 + ch, sum);
      }
    }
  }
}

// The target and where it rests (Spec.table).
struct CylinderGeometry {
  double radius = 0.0275;
  double length = 0.115;
  double table_z = 1.0625;  // the table top the cylinder stands (or lies) on
  double uprightCentreZ() const { return table_z + 0.5 * length; }
  double lyingCentreZ() const { return table_z + radius; }
};

struct Frame {
  CameraView view;
  std::vector<std::uint8_t> rgb;  // row-major, top row first, 3 bytes per pixel

  // Throws std::invalid_argument for an empty frame or pixels that do not match the view.
  void validate() const;
};

}  // namespace reach::vision
