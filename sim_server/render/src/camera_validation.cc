#include <cmath>
#include <stdexcept>
#include <string>

#include "reach/render/renderer.h"

namespace reach::render {
namespace {

void requireFinite(const Eigen::Vector3d& v, const char* name) {
  if (!v.allFinite()) throw std::invalid_argument(std::string("camera ") + name + " is not finite");
}

}  // namespace

void validateCamera(const CameraParams& c) {
  if (c.width < 1 || c.width > Renderer::kMaxSide || c.height < 1 ||
      c.height > Renderer::kMaxSide) {
    throw std::invalid_argument("image size " + std::to_string(c.width) + "x" +
                                std::to_string(c.height) + " outside [1, " +
                                std::to_string(Renderer::kMaxSide) + "] per side");
  }
  if (!std::isfinite(c.fov_y) || c.fov_y <= 0.0 || c.fov_y >= 3.1) {
    throw std::invalid_argument("camera fov_y must be finite and in (0, 3.1) rad");
  }
  requireFinite(c.eye, "eye");
  requireFinite(c.look_at, "look_at");
  requireFinite(c.up, "up");
  if (!std::isfinite(c.near_plane) || !std::isfinite(c.far_plane) || c.near_plane <= 0.0 ||
      c.far_plane <= c.near_plane) {
    throw std::invalid_argument("camera clip planes need 0 < near < far, both finite");
  }
  worldFromCamera(c);  // throws std::invalid_argument for a degenerate pose
}

}  // namespace reach::render
