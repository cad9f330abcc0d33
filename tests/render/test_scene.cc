#include "test_scene.h"

namespace reach::render::testing {

sim::PosedShape box(const Eigen::Vector3d& centre, const Eigen::Vector3d& size,
                    const Eigen::Vector4f& rgba) {
  sim::PosedShape s;
  s.shape.type = sim::Shape::Type::kBox;
  s.shape.size = size;
  s.shape.rgba = rgba;
  s.pose.translation() = centre;
  return s;
}

sim::PosedShape table() {
  const double thickness = 0.05;
  return box({0, 0, kTableTopZ - 0.5 * thickness}, {1.3, 1.3, thickness}, {0.55f, 0.35f, 0.2f, 1});
}

sim::PosedShape target(double x, double y) {
  sim::PosedShape s;
  s.shape.type = sim::Shape::Type::kCylinder;
  s.shape.size = {kTargetRadius, kTargetLength, 0};
  s.shape.rgba = {0.1f, 0.15f, 0.9f, 1};
  s.pose.translation() = Eigen::Vector3d(x, y, kTargetCentreZ);
  return s;
}

// Ratios rather than differences: shading scales all channels alike, and the brown table's
// red-to-green ratio (1.6) stays far below these.
bool isBlue(const std::uint8_t* p) { return p[2] > 50 && p[2] > 3 * p[0] && p[2] > 3 * p[1]; }
bool isRed(const std::uint8_t* p) { return p[0] > 50 && p[0] > 3 * p[1] && p[0] > 3 * p[2]; }

std::optional<Blob> findBlob(const Image& image, const PixelTest& test) {
  Blob b;
  b.min_corner = Eigen::Vector2d::Constant(1e9);
  b.max_corner = Eigen::Vector2d::Constant(-1e9);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int row = 0; row < image.height; ++row) {
    for (int col = 0; col < image.width; ++col) {
      const std::size_t i = (static_cast<std::size_t>(row) * image.width + col) * 3;
      if (!test(&image.rgb[i])) continue;
      sum += Eigen::Vector2d(col + 0.5, row + 0.5);
      b.min_corner = b.min_corner.cwiseMin(Eigen::Vector2d(col, row));
      b.max_corner = b.max_corner.cwiseMax(Eigen::Vector2d(col + 1, row + 1));
      ++b.pixels;
    }
  }
  if (b.pixels == 0) return std::nullopt;
  b.centre = sum / b.pixels;
  return b;
}

Renderer& sharedRenderer() {
  static const std::unique_ptr<Renderer> renderer = Renderer::create(Renderer::Backend::kOpenGl);
  return *renderer;
}

}  // namespace reach::render::testing
