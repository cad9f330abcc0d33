// Contact flags after an execute: arm on the table, the physical cylinder pushed, the ghost.
#include <gtest/gtest.h>

#include "sim_fixture.h"

namespace reach::sim {
namespace {

using namespace testing;

TEST(Contacts, ZeroPoseTouchesNothing) {
  auto world = makeWorld();
  world->reset({});
  // The base and link 1 overlap the table top (they stand in its cut-out): filtered out.
  const StepResult r = world->execute(std::vector<double>(6, 0.0), TargetKind::kAbsolute);
  EXPECT_FALSE(r.observation.contacts.arm_table);
  EXPECT_TRUE(r.settled);
}

TEST(Contacts, ArmDrivenIntoTheTable) {
  auto world = makeWorld();
  world->reset({});
  // Upper arm forward and level, forearm straight down: the hand must end on the table.
  const std::vector<double> q = {0.0, -1.5, 1.5, 0.0, 0.0, 0.0};
  ASSERT_LT(lowestPoint(hollieFk(q)), 1.0);
  const StepResult r = world->execute(q, TargetKind::kAbsolute);
  EXPECT_TRUE(r.observation.contacts.arm_table);
  EXPECT_GT(lowestPoint(hollieFk(r.observation.q)), 1.0);  // held up by the table
}

// A low pose of the hand and a sweep of joint 1 through the place where it ends.
struct Sweep {
  std::vector<double> start, end;
  Eigen::Vector3d hit;
};

Sweep sweepThroughCylinderHeight() {
  std::vector<double> q = {0.5178, -0.9, 1.1781, -0.0345, -0.6, 0};
  while (hollieFk(q).tool.translation().z() > 1.14) q[1] -= 0.01;  // lower the hand
  Sweep s;
  s.hit = hollieFk(q).tool.translation();
  s.start = s.end = q;
  s.start[0] -= 0.5;
  s.end[0] += 0.5;
  return s;
}

TEST(Contacts, PhysicalCylinderIsPushed) {
  SessionOptions o;
  o.physical_cylinder = true;
  auto world = makeWorld(1, o);
  const Sweep s = sweepThroughCylinderHeight();
  const Observation at_reset = world->reset({.mode = TargetMode::kExplicit, .target = s.hit});
  // Resting on the table: the first (short) execute leaves it where it was.
  const StepResult settle = world->execute(s.start, TargetKind::kAbsolute);
  EXPECT_FALSE(settle.observation.contacts.cylinder_moved);
  EXPECT_LT((settle.observation.cylinder - at_reset.cylinder).norm(), 1e-3);
  const StepResult r = world->execute(s.end, TargetKind::kAbsolute);
  EXPECT_TRUE(r.observation.contacts.cylinder_moved);
  EXPECT_GT((r.observation.cylinder - at_reset.cylinder).norm(), 0.005);
  // With a physical cylinder the goal is where it stands now.
  EXPECT_EQ(r.observation.target, r.observation.cylinder);
  EXPECT_NEAR(r.distance, (r.observation.end_effector - r.observation.cylinder).norm(), 1e-12);
  // A new episode puts it back upright on its new spot.
  const Observation next = world->reset({.mode = TargetMode::kFixed, .target = std::nullopt});
  EXPECT_FALSE(next.contacts.cylinder_moved);
  EXPECT_FALSE(next.contacts.cylinder_toppled);
  EXPECT_LT((next.cylinder - Eigen::Vector3d(0.45, 0.40, 1.12)).norm(), 1e-6)
      << next.cylinder.transpose();
}

TEST(Contacts, GhostCylinderNeverMoves) {
  auto world = makeWorld();
  const Sweep s = sweepThroughCylinderHeight();
  world->reset({.mode = TargetMode::kExplicit, .target = s.hit});
  world->execute(s.start, TargetKind::kAbsolute);
  const StepResult r = world->execute(s.end, TargetKind::kAbsolute);
  EXPECT_EQ(r.observation.cylinder, Eigen::Vector3d(s.hit.x(), s.hit.y(), 1.12));
  EXPECT_FALSE(r.observation.contacts.cylinder_moved);
  EXPECT_FALSE(r.observation.contacts.arm_cylinder);
}

TEST(Contacts, VisualShapesCoverArmTableAndCylinder) {
  auto world = makeWorld();
  world->reset({.mode = TargetMode::kFixed, .target = std::nullopt});
  std::vector<PosedShape> shapes;
  shapes.reserve(64);
  const auto* data = shapes.data();
  world->visualShapes(shapes);
  EXPECT_EQ(shapes.data(), data);  // no reallocation when the capacity suffices
  std::size_t arm = 0;
  for (const auto& l : hollieModel()->links) arm += l.visuals.size();
  ASSERT_EQ(shapes.size(), arm + 2);
  EXPECT_EQ(shapes[arm].shape.type, Shape::Type::kBox);
  EXPECT_NEAR(shapes[arm].pose.translation().z() + 0.5 * shapes[arm].shape.size.z(), 1.0625, 1e-9);
  EXPECT_EQ(shapes[arm + 1].shape.type, Shape::Type::kCylinder);
  EXPECT_TRUE(shapes[arm + 1].pose.translation().isApprox(Eigen::Vector3d(0.45, 0.40, 1.12)));
  EXPECT_GT(shapes[arm + 1].shape.rgba[2], 0.9f);  // blue
}

}  // namespace
}  // namespace reach::sim
