#pragma once
// Primitive shapes as the URDF describes them; used for collision (Bullet) and for
// rendering, so this header carries no Bullet or GL types.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace reach::sim {

struct Shape {
  enum class Type { kBox, kCylinder, kSphere, kCapsule };
  Type type = Type::kBox;
  // kBox: full extents (x, y, z); kCylinder / kCapsule: (radius, length, -) along local z
  // (a capsule's length excludes its caps); kSphere: (radius, -, -).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // in the owning frame
  Eigen::Vector4f rgba{0.7f, 0.7f, 0.7f, 1.0f};
};

// A shape placed in the world, ready to draw.
struct PosedShape {
  Shape shape;  // shape.origin is ignored; pose is the world pose
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

}  // namespace reach::sim
