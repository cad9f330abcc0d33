#pragma once
// Unit primitives, counter-clockwise seen from outside, interleaved position + normal:
// box [-0.5, 0.5]^3; cylinder radius 1, z in [-0.5, 0.5], with caps; sphere radius 1.
// A capsule is drawn as a cylinder plus two spheres, since scaling cannot keep its caps round.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "reach/sim/geometry.h"

namespace reach::render {

struct MeshRange {
  std::uint32_t first_index = 0;  // into UnitMeshes::indices
  std::uint32_t index_count = 0;
};

struct UnitMeshes {
  std::vector<float> vertices;  // x y z nx ny nz per vertex
  std::vector<std::uint32_t> indices;
  MeshRange box, cylinder, sphere;
};

UnitMeshes buildUnitMeshes(int segments = 24, int stacks = 12);

enum class UnitMesh { kBox, kCylinder, kSphere };

// Calls fn(pose, scale, mesh) for each unit mesh that draws the shape, in drawing order (a
// capsule: its cylinder, then the caps at +z and -z). Degenerate shapes cover no pixels.
template <class Fn>
void forEachUnitMesh(const sim::PosedShape& s, Fn&& fn) {
  const auto draw = [&fn](const Eigen::Isometry3d& pose, const Eigen::Vector3d& scale,
                          UnitMesh mesh) {
    if ((scale.array() <= 0.0).any()) return;
    fn(pose, scale, mesh);
  };
  const Eigen::Vector3d& size = s.shape.size;
  using Type = sim::Shape::Type;
  switch (s.shape.type) {
    case Type::kBox:
      draw(s.pose, size, UnitMesh::kBox);
      break;
    case Type::kCylinder:
      draw(s.pose, {size.x(), size.x(), size.y()}, UnitMesh::kCylinder);
      break;
    case Type::kSphere:
      draw(s.pose, Eigen::Vector3d::Constant(size.x()), UnitMesh::kSphere);
      break;
    case Type::kCapsule: {
      const double r = size.x(), half = 0.5 * size.y();
      const Eigen::Vector3d ball = Eigen::Vector3d::Constant(r);
      draw(s.pose, {r, r, size.y()}, UnitMesh::kCylinder);
      draw(s.pose * Eigen::Translation3d(0, 0, half), ball, UnitMesh::kSphere);
      draw(s.pose * Eigen::Translation3d(0, 0, -half), ball, UnitMesh::kSphere);
      break;
    }
  }
}

}  // namespace reach::render
