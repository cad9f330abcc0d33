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

std::vector<sim::PosedShape> randomScene(Rng& rng) {
  std::vector<sim::PosedShape> s = {table(),
                                    target(rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4))};
  for (int i = 0; i < 8; ++i) {
    sim::PosedShape p;
    p.shape.type = static_cast<sim::Shape::Type>(i % 4);
    p.shape.size = {rng.uniform(0.03, 0.08), rng.uniform(0.05, 0.3), rng.uniform(0.05, 0.2)};
    p.shape.rgba = {static_cast<float>(rng.uniform()), static_cast<float>(rng.uniform()),
                    static_cast<float>(rng.uniform()), 1.0f};
    p.pose.translation() =
        Eigen::Vector3d(rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(1.1, 2.0));
    p.pose.linear() =
        Eigen::AngleAxisd(rng.uniform(-3, 3),
                          Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized())
            .toRotationMatrix();
    s.push_back(p);
  }
  return s;
}

CameraParams obliqueCamera(int width, int height) {
  CameraParams c;
  c.width = width;
  c.height = height;
  c.eye = {0.8, -1.5, 2.5};
  c.look_at = {0, 0, 1.1};
  c.up = {0, 0, 1};
  return c;
}

std::vector<sim::PosedShape> armScene() {
  const Eigen::Vector4f grey(0.6f, 0.6f, 0.62f, 1.0f);
  const auto make = [](sim::Shape::Type type, const Eigen::Vector3d& size,
                       const Eigen::Isometry3d& pose, const Eigen::Vector4f& rgba) {
    sim::PosedShape s;
    s.shape.type = type;
    s.shape.size = size;
    s.shape.rgba = rgba;
    s.pose = pose;
    return s;
  };
  std::vector<sim::PosedShape> scene = {table(), target(0.3, -0.2)};
  Eigen::Isometry3d joint(Eigen::Translation3d(0, 0.4, 1.0));
  const double lengths[] = {0.11, 0.35, 0.305, 0.10, 0.06};
  const double bends[] = {0.0, -0.9, 1.2, -0.4, 0.3};
  for (int i = 0; i < 5; ++i) {
    joint = joint * Eigen::AngleAxisd(bends[i], Eigen::Vector3d::UnitX());
    const Eigen::Isometry3d mid = joint * Eigen::Translation3d(0, 0, 0.5 * lengths[i]);
    scene.push_back(make(sim::Shape::Type::kCapsule, {0.05, lengths[i], 0}, mid, grey));
    scene.push_back(make(sim::Shape::Type::kSphere, {0.055, 0, 0}, joint, grey));
    scene.push_back(make(sim::Shape::Type::kBox, {0.06, 0.06, 0.5 * lengths[i]}, mid, grey));
    joint = joint * Eigen::Translation3d(0, 0, lengths[i]);
  }
  for (int f = 0; f < 5; ++f) {
    const Eigen::Isometry3d finger = joint * Eigen::Translation3d(0.02 * (f - 2), 0, 0.05);
    scene.push_back(make(sim::Shape::Type::kCylinder, {0.008, 0.09, 0}, finger, grey));
  }
  return scene;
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
