#pragma once
// Unit primitives, counter-clockwise seen from outside, interleaved position + normal:
// box [-0.5, 0.5]^3; cylinder radius 1, z in [-0.5, 0.5], with caps; sphere radius 1.
// A capsule is drawn as a cylinder plus two spheres, since scaling cannot keep its caps round.
#include <cstdint>
#include <vector>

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

}  // namespace reach::render
