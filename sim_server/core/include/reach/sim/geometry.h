#pragma once
// Primitive shapes as the URDF describes them; used for collision (Bullet) and for
// rendering, so this header carries no Bullet or GL types.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace reach::sim {

// A procedural pattern over a shape's colour, a function of the world position so that both
// renderers draw the same pattern: fine grain (wood-like streaks along world x) and a few
// darker stains. All zero: the plain colour, as before textures existed.
struct SurfaceTexture {
  float grain = 0.0f;      // relative brightness swing of the streaks, in [0, 1)
  float stains = 0.0f;     // darkening at a stain's centre, in [0, 1)
  float scale_m = 0.05f;   // size of one noise cell (streaks are longer, stains larger)
  std::uint32_t seed = 0;  // which pattern
  bool any() const { return grain > 0.0f || stains > 0.0f; }
};

struct Shape {
  enum class Type { kBox, kCylinder, kSphere, kCapsule };
  Type type = Type::kBox;
  // kBox: full extents (x, y, z); kCylinder / kCapsule: (radius, length, -) along local z
  // (a capsule's length excludes its caps); kSphere: (radius, -, -).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // in the owning frame
  Eigen::Vector4f rgba{0.7f, 0.7f, 0.7f, 1.0f};
  SurfaceTexture texture;
};

// A shape placed in the world, ready to draw.
struct PosedShape {
  Shape shape;  // shape.origin is ignored; pose is the world pose
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

}  // namespace reach::sim
