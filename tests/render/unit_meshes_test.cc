// Back-face culling is on, so every triangle must wind counter-clockwise seen from outside.
#include "unit_meshes.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace reach::render {
namespace {

Eigen::Vector3f position(const UnitMeshes& m, std::uint32_t i) {
  return Eigen::Vector3f(m.vertices[6 * i], m.vertices[6 * i + 1], m.vertices[6 * i + 2]);
}
Eigen::Vector3f normal(const UnitMeshes& m, std::uint32_t i) {
  return Eigen::Vector3f(m.vertices[6 * i + 3], m.vertices[6 * i + 4], m.vertices[6 * i + 5]);
}

// Every non-degenerate face of these convex, origin-centred meshes faces away from the origin
// and agrees with its vertex normals.
void expectOutwardFacing(const UnitMeshes& m, const MeshRange& r, float extent) {
  int checked = 0;
  for (std::uint32_t t = r.first_index; t < r.first_index + r.index_count; t += 3) {
    const std::uint32_t a = m.indices[t], b = m.indices[t + 1], c = m.indices[t + 2];
    const Eigen::Vector3f pa = position(m, a), pb = position(m, b), pc = position(m, c);
    const Eigen::Vector3f face = (pb - pa).cross(pc - pa);
    if (face.norm() < 1e-7f) continue;  // sphere poles
    EXPECT_GT(face.dot(pa + pb + pc), 0.0f) << "triangle " << t / 3;
    EXPECT_GT(face.dot(normal(m, a) + normal(m, b) + normal(m, c)), 0.0f);
    EXPECT_LE(pa.cwiseAbs().maxCoeff(), extent + 1e-6f);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(UnitMeshes, AllFacesPointOutwards) {
  const UnitMeshes m = buildUnitMeshes(16, 8);
  expectOutwardFacing(m, m.box, 0.5f);
  expectOutwardFacing(m, m.cylinder, 1.0f);
  expectOutwardFacing(m, m.sphere, 1.0f);
  EXPECT_EQ(m.box.index_count, 36u);
  EXPECT_EQ(m.cylinder.index_count, 16u * 12u);
  EXPECT_EQ(m.sphere.index_count, 16u * 8u * 6u);
}

}  // namespace
}  // namespace reach::render
