#include "bullet_shapes.h"

namespace reach::sim {
namespace {

std::unique_ptr<btCollisionShape> primitive(const Shape& s) {
  switch (s.type) {
    case Shape::Type::kBox:
      return std::make_unique<btBoxShape>(toBt(0.5 * s.size));
    case Shape::Type::kCylinder:
      return std::make_unique<btCylinderShapeZ>(btVector3(s.size[0], s.size[0], 0.5 * s.size[1]));
    case Shape::Type::kSphere:
      return std::make_unique<btSphereShape>(s.size[0]);
    case Shape::Type::kCapsule:
      return std::make_unique<btCapsuleShapeZ>(s.size[0], s.size[1]);
  }
  return nullptr;
}

}  // namespace

btTransform toBt(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()),
                     toBt(Eigen::Vector3d(t.translation())));
}

Eigen::Isometry3d toEigen(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  out.translation() = toEigen(t.getOrigin());
  return out;
}

btCollisionShape* makeCollisionShape(std::span<const Shape> shapes,
                                     const Eigen::Isometry3d& frame_from_owner,
                                     std::vector<std::unique_ptr<btCollisionShape>>& owned) {
  if (shapes.empty()) return nullptr;
  if (shapes.size() == 1) {
    const Eigen::Isometry3d pose = frame_from_owner * shapes[0].origin;
    if (pose.isApprox(Eigen::Isometry3d::Identity(), 1e-12)) {
      owned.push_back(primitive(shapes[0]));
      return owned.back().get();
    }
  }
  auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/false,
                                                    static_cast<int>(shapes.size()));
  for (const Shape& s : shapes) {
    owned.push_back(primitive(s));
    compound->addChildShape(toBt(frame_from_owner * s.origin), owned.back().get());
  }
  owned.push_back(std::move(compound));
  return owned.back().get();
}

}  // namespace reach::sim
