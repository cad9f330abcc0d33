#include "clutter_bodies.h"

#include "bullet_shapes.h"

namespace reach::sim {

void ClutterBodies::clear() {
  for (auto& b : bodies_) world_.removeRigidBody(b.get());
  bodies_.clear();
  shapes_.clear();
}

void ClutterBodies::rebuild(std::span<const ClutterObject> objects) {
  clear();
  for (const ClutterObject& o : objects) {
    Shape local = o.shape;
    local.origin = Eigen::Isometry3d::Identity();
    btCollisionShape* shape = makeCollisionShape(std::span<const Shape>(&local, 1),
                                                 Eigen::Isometry3d::Identity(), shapes_);
    if (!shape) continue;
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape);
    info.m_startWorldTransform = toBt(o.pose);
    info.m_friction = 0.6;
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(role_);
    world_.addRigidBody(body.get(), group_, mask_);
    bodies_.push_back(std::move(body));
  }
}

}  // namespace reach::sim
