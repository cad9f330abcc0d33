#include "unit_meshes.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace reach::render {
namespace {

class MeshBuilder {
 public:
  explicit MeshBuilder(UnitMeshes& m) : m_(m) {}

  std::uint32_t vertex(const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
    m_.vertices.insert(m_.vertices.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z()});
    return static_cast<std::uint32_t>(m_.vertices.size() / 6 - 1);
  }
  void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    m_.indices.insert(m_.indices.end(), {a, b, c});
  }
  // Corners a, b, c, d counter-clockwise seen from the side the normal faces.
  void quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    triangle(a, b, c);
    triangle(a, c, d);
  }
  std::uint32_t indexCount() const { return static_cast<std::uint32_t>(m_.indices.size()); }

 private:
  UnitMeshes& m_;
};

MeshRange addBox(MeshBuilder& b) {
  const std::uint32_t first = b.indexCount();
  // (normal, u, v) with u x v = normal, so (-,-), (+,-), (+,+), (-,+) runs counter-clockwise.
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY(),
                        z = Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f faces[6][3] = {{x, y, z},  {-x, z, y}, {y, z, x},
                                       {-y, x, z}, {z, x, y},  {-z, y, x}};
  for (const auto& f : faces) {
    const Eigen::Vector3f c = 0.5f * f[0];
    const Eigen::Vector3f u = 0.5f * f[1], v = 0.5f * f[2];
    b.quad(b.vertex(c - u - v, f[0]), b.vertex(c + u - v, f[0]), b.vertex(c + u + v, f[0]),
           b.vertex(c - u + v, f[0]));
  }
  return {first, b.indexCount() - first};
}

// Vertices are shared between neighbouring triangles wherever the normal is continuous:
// llvmpipe transforms every vertex on one thread, so vertex count bounds the frame rate.
MeshRange addCylinder(MeshBuilder& b, int segments) {
  const std::uint32_t first = b.indexCount();
  const Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f lo = -0.5f * up, hi = 0.5f * up;
  auto ring = [segments](int i) {
    const float a = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / segments;
    return Eigen::Vector3f(std::cos(a), std::sin(a), 0.0f);
  };
  const std::uint32_t top_centre = b.vertex(hi, up);
  const std::uint32_t bottom_centre = b.vertex(lo, -up);
  std::uint32_t side = 0, top = 0, bottom = 0;  // first of each ring's segments + 1 vertices
  for (int i = 0; i <= segments; ++i) {
    const Eigen::Vector3f r = ring(i);
    const std::uint32_t s0 = b.vertex(r + lo, r);
    b.vertex(r + hi, r);
    const std::uint32_t t0 = b.vertex(r + hi, up);
    const std::uint32_t b0 = b.vertex(r + lo, -up);
    if (i == 0) side = s0, top = t0, bottom = b0;
  }
  constexpr std::uint32_t kStride = 4;  // vertices per ring step
  for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(segments); ++i) {
    const std::uint32_t s0 = side + kStride * i, s1 = s0 + kStride;
    // Side: tangent (growing angle) x up points outwards.
    b.quad(s0, s1, s1 + 1, s0 + 1);
    b.triangle(top_centre, top + kStride * i, top + kStride * (i + 1));
    b.triangle(bottom_centre, bottom + kStride * (i + 1), bottom + kStride * i);
  }
  return {first, b.indexCount() - first};
}

MeshRange addSphere(MeshBuilder& b, int segments, int stacks) {
  const std::uint32_t first = b.indexCount();
  const auto columns = static_cast<std::uint32_t>(segments + 1);
  std::uint32_t base = 0;
  for (int j = 0; j <= stacks; ++j) {
    const float lat = std::numbers::pi_v<float> * (static_cast<float>(j) / stacks - 0.5f);
    for (int i = 0; i <= segments; ++i) {
      const float lon = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / segments;
      const Eigen::Vector3f p(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon),
                              std::sin(lat));
      const std::uint32_t v = b.vertex(p, p);
      if (i == 0 && j == 0) base = v;
    }
  }
  for (std::uint32_t j = 0; j < static_cast<std::uint32_t>(stacks); ++j) {
    for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(segments); ++i) {
      const std::uint32_t v = base + j * columns + i;
      b.quad(v, v + 1, v + 1 + columns, v + columns);
    }
  }
  return {first, b.indexCount() - first};
}

}  // namespace

UnitMeshes buildUnitMeshes(int segments, int stacks) {
  UnitMeshes m;
  MeshBuilder b(m);
  m.box = addBox(b);
  m.cylinder = addCylinder(b, segments);
  m.sphere = addSphere(b, segments, stacks);
  return m;
}

}  // namespace reach::render
