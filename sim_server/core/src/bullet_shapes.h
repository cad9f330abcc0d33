#pragma once
// URDF primitives -> Bullet collision shapes, and Eigen <-> Bullet conversions.
#include <btBulletDynamicsCommon.h>

#include <memory>
#include <span>
#include <vector>

#include "reach/sim/geometry.h"

namespace reach::sim {

inline btVector3 toBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d toEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btTransform toBt(const Eigen::Isometry3d& t);
Eigen::Isometry3d toEigen(const btTransform& t);

// One shape for the given primitives placed at frame_from_owner * shape.origin; a
// btCompoundShape unless it is a single primitive at the identity. Every created shape is
// appended to `owned` (children before their compound). nullptr when `shapes` is empty.
btCollisionShape* makeCollisionShape(std::span<const Shape> shapes,
                                     const Eigen::Isometry3d& frame_from_owner,
                                     std::vector<std::unique_ptr<btCollisionShape>>& owned);

}  // namespace reach::sim
