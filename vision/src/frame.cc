#include "reach/vision/frame.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace reach::vision {

void CameraView::validate() const {
  if (width <= 0 || height <= 0 || width > 4096 || height > 4096) {
    throw std::invalid_argument("camera view of " + std::to_string(width) + "x" +
                                std::to_string(height) + " pixels; expected 1..4096 a side");
  }
  const Intrinsics& k = intrinsics;
  if (!(k.fx > 0 && k.fy > 0 && std::isfinite(k.fx) && std::isfinite(k.fy) && std::isfinite(k.cx) &&
        std::isfinite(k.cy))) {
    throw std::invalid_argument("camera intrinsics must be finite with positive focal lengths");
  }
  const Eigen::Matrix3d r = world_from_camera.linear();
  if (!((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6) ||
      !world_from_camera.translation().allFinite()) {
    throw std::invalid_argument("camera rotation is not orthonormal (or the position not finite)");
  }
}

CameraView viewOf(const CameraParams& params) {
  CameraView v;
  v.width = params.width;
  v.height = params.height;
  v.intrinsics = intrinsicsFor(params);
  v.world_from_camera = worldFromCamera(params);
  return v;
}

void Frame::validate() const {
  view.validate();
  const std::size_t expected = static_cast<std::size_t>(view.width) * view.height * 3;
  if (rgb.empty()) throw std::invalid_argument("empty frame: no pixels");
  if (rgb.size() != expected) {
    throw std::invalid_argument("frame has " + std::to_string(rgb.size()) + " bytes; a " +
                                std::to_string(view.width) + "x" + std::to_string(view.height) +
                                " RGB frame has " + std::to_string(expected));
  }
}

}  // namespace reach::vision
