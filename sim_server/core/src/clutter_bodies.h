#pragma once
// The static Bullet bodies of an appearance's clutter: rebuilt at every reset, so that no
// pair or manifold of an earlier layout survives into the next episode.
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include <memory>
#include <span>
#include <vector>

#include "reach/sim/appearance.h"

namespace reach::sim {

class ClutterBodies {
 public:
  // group / mask: the bodies' collision filter; role: their user index (contact reports).
  ClutterBodies(btMultiBodyDynamicsWorld& world, int group, int mask, int role)
      : world_(world), group_(group), mask_(mask), role_(role) {}
  ~ClutterBodies() { clear(); }
  ClutterBodies(const ClutterBodies&) = delete;
  ClutterBodies& operator=(const ClutterBodies&) = delete;

  void rebuild(std::span<const ClutterObject> objects);
  void clear();

 private:
  btMultiBodyDynamicsWorld& world_;
  int group_, mask_, role_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
};

}  // namespace reach::sim
