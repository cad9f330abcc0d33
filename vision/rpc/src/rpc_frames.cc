#include "reach/vision/rpc_frames.h"

#include <stdexcept>

#include "reach/common/png.h"

namespace reach::vision {

CameraView viewOf(const v1::CameraResponse& r) {
  CameraView v;
  v.width = static_cast<int>(r.width());
  v.height = static_cast<int>(r.height());
  v.intrinsics = {r.intrinsics().fx(), r.intrinsics().fy(), r.intrinsics().cx(),
                  r.intrinsics().cy()};
  if (r.camera_rotation_size() != 9) throw std::runtime_error("camera reply without a rotation");
  for (int k = 0; k < 9; ++k) v.world_from_camera.linear()(k / 3, k % 3) = r.camera_rotation(k);
  v.world_from_camera.translation() =
      Eigen::Vector3d(r.camera_position().x(), r.camera_position().y(), r.camera_position().z());
  try {
    v.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("camera reply: ") + e.what());
  }
  return v;
}

void frameOf(const v1::CameraResponse& r, Frame& out) {
  out.view = viewOf(r);
  if (r.encoding() == v1::IMAGE_ENCODING_PNG) {
    png::RgbImage image = png::decode(r.rgb());
    out.rgb = std::move(image.rgb);
  } else {
    out.rgb.assign(r.rgb().begin(), r.rgb().end());
  }
  try {
    out.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("camera reply: ") + e.what());
  }
}

}  // namespace reach::vision
