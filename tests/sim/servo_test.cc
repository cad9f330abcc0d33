// The servo against the table (stall instead of chatter) and holding joints in free motion.
#include <gtest/gtest.h>

#include "reach/common/action_space.h"
#include "reach/common/rng.h"
#include "sim_fixture.h"

namespace reach::sim {
namespace {

using namespace testing;

// A3 targets whose pose would put the elbow, wrist or tool below the table surface.
// Only poses above the table top count: beyond its edges the arm may go lower freely.
bool overTheTable(const Eigen::Vector3d& p) {
  const TableConfig& t = hollieScene()->table;
  const double margin = 0.05;
  return std::abs(p.x() - t.centre.x()) < 0.5 * t.size.x() - margin &&
         std::abs(p.y() - t.centre.y()) < 0.5 * t.size.y() - margin;
}

bool drivesIntoTheTable(std::span<const double> q) {
  const FkResult fk = hollieFk(q);
  const double surface = hollieScene()->table.surfaceZ();
  bool below = fk.tool.translation().z() < surface - 0.05;
  bool over = overTheTable(fk.tool.translation());
  for (std::size_t i = 3; i < fk.link_frames.size(); ++i) {
    const Eigen::Vector3d p = fk.link_frames[i].translation();
    below |= p.z() < surface - 0.05;
    over &= overTheTable(p);
  }
  return below && over;
}

std::vector<std::vector<double>> tableTargets(std::uint64_t seed, int count) {
  const auto a3 = *findActionSpace("A3");
  Rng rng(seed);
  std::vector<std::vector<double>> out;
  while (static_cast<int>(out.size()) < count) {
    std::vector<double> q(6);
    for (int j = 0; j < 6; ++j) q[j] = rng.uniform(a3.low[j], a3.high[j]);
    if (drivesIntoTheTable(q)) out.push_back(q);
  }
  return out;
}

TEST(Servo, ArmDrivenIntoTheTableSettlesBeforeTheTimeout) {
  auto world = makeWorld();
  const auto max_steps = static_cast<std::uint32_t>(5.0 * 240.0);
  const auto targets = tableTargets(11, 40);
  std::uint64_t total = 0;
  int touching = 0;
  for (const auto& q : targets) {
    world->reset({});
    const StepResult r = world->execute(q, TargetKind::kAbsolute);
    EXPECT_TRUE(r.settled);
    EXPECT_LT(r.physics_steps, max_steps);
    // Held up by the table, short of the pose, not pushed through it.
    EXPECT_GT(lowestPoint(hollieFk(r.observation.q)), 1.0);
    double error = 0.0;
    for (int j = 0; j < 6; ++j) error += std::abs(r.observation.q[j] - q[j]);
    EXPECT_GT(error, 0.05);
    touching += r.observation.contacts.arm_table ? 1 : 0;
    total += r.physics_steps;
  }
  // Most stall resting on the table; a few hold a few mm above it after rebounding.
  EXPECT_GE(touching, 30);
  // Stalling in contact keeps a blocked episode about as short as a free one.
  EXPECT_LT(static_cast<double>(total) / targets.size(), 150.0);
}

// Joints 4-6 commanded to 0 while joints 1-3 swing the arm through free space: inertial
// coupling deflects them only slightly on the way, and they end within 2 mrad of 0.
TEST(Servo, HeldJointsEndWithin2mradAfterAFreeMove) {
  const std::vector<double> q = {0.8, -0.5, 1.0, 0.0, 0.0, 0.0};
  ASSERT_GT(lowestPoint(hollieFk(q)), 1.15);
  auto world = makeWorld();
  world->reset({});
  const StepResult r = world->execute(q, TargetKind::kAbsolute);
  EXPECT_TRUE(r.settled);
  EXPECT_FALSE(r.observation.contacts.arm_table);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(r.observation.q[j], q[j], 2e-3) << j;
}

// Worst deflection of joints 4-6 over a one-step-per-execute run of the same move.
double worstWristDeflection(bool feed_forward) {
  const std::vector<double> q = {0.8, -0.5, 1.0, 0.0, 0.0, 0.0};
  auto scene = std::make_shared<SceneConfig>(*hollieScene());
  scene->physics.servo_feed_forward = feed_forward;
  SessionOptions o;
  o.timeout_s = 1.0 / 240.0;
  SimWorld world(hollieModel(), scene, o, 1);
  world.reset({});
  double worst = 0.0;
  for (int step = 0; step < 120; ++step) {
    const StepResult r = world.execute(q, TargetKind::kAbsolute);
    for (int j = 3; j < 6; ++j) worst = std::max(worst, std::abs(r.observation.q[j]));
  }
  return worst;
}

// Feed-forward torques are what let the solver's motor rows hold the wrist during a fast
// move (measured: ~12 mrad with them, ~107 mrad without, at the same iteration count).
TEST(Servo, FeedForwardKeepsTheWristNearlyStillDuringAFastMove) {
  const double with = worstWristDeflection(true);
  EXPECT_LT(with, 0.03);
  EXPECT_GT(worstWristDeflection(false), 3.0 * with);
}

}  // namespace
}  // namespace reach::sim
