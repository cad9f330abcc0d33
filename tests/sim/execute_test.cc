// Servo, stability rule, validation and bookkeeping of SimWorld::execute.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "reach/common/rng.h"
#include "reach/sim/sim_error.h"
#include "sim_fixture.h"

namespace reach::sim {
namespace {

using namespace testing;

// Random targets inside the limits whose pose keeps every link well above the table.
std::vector<double> freeTargets(Rng& rng) {
  for (;;) {
    std::vector<double> q(6);
    for (int j = 0; j < 6; ++j) {
      const JointDesc& d = hollieModel()->joints[j];
      q[j] = rng.uniform(0.6 * d.lower, 0.6 * d.upper);
    }
    if (lowestPoint(hollieFk(q)) > 1.3) return q;
  }
}

void expectSameObservation(const Observation& a, const Observation& b) {
  EXPECT_EQ(a.flat(), b.flat());
  EXPECT_EQ(a.qd, b.qd);
  EXPECT_EQ(a.episode_step, b.episode_step);
  EXPECT_EQ(a.sim_time_s, b.sim_time_s);
}

TEST(Execute, MotorsReachRandomFreeTargetsWithin2mrad) {
  auto world = makeWorld();
  Rng rng(5);
  for (int trial = 0; trial < 15; ++trial) {
    world->reset({});
    const auto q = freeTargets(rng);
    const StepResult r = world->execute(q, TargetKind::kAbsolute);
    EXPECT_TRUE(r.settled);
    EXPECT_FALSE(r.observation.contacts.arm_table);
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(r.observation.q[j], q[j], 2e-3) << trial << " " << j;
    EXPECT_LT(r.physics_steps, 240u);  // under a simulated second
  }
}

TEST(Execute, SmallMoveSettlesAfterOneWindow) {
  auto world = makeWorld();
  world->reset({});
  const std::vector<double> q = {1e-4, 0, 0, 0, 0, 0};
  const StepResult r = world->execute(q, TargetKind::kAbsolute);
  EXPECT_TRUE(r.settled);
  // 0.1 s window at 240 Hz = 24 steps: nothing moves 1 mm, so the first window suffices.
  EXPECT_EQ(r.physics_steps, 24u);
  EXPECT_DOUBLE_EQ(r.sim_time_s, 24.0 / 240.0);
}

TEST(Execute, TinyTimeoutIsNotSettled) {
  SessionOptions o;
  o.timeout_s = 0.05;
  auto world = makeWorld(1, o);
  world->reset({});
  const std::vector<double> q = {1.0, -0.5, 1.0, 0, 0.5, 0};
  const StepResult r = world->execute(q, TargetKind::kAbsolute);
  EXPECT_FALSE(r.settled);
  EXPECT_EQ(r.physics_steps, 12u);  // 0.05 s * 240 Hz
}

TEST(Execute, ClampsToLimitsAndReportsIt) {
  auto world = makeWorld();
  world->reset({});
  const std::vector<double> q = {0.2, -3.0, 0.1, 0, 5.0, 0};
  const StepResult r = world->execute(q, TargetKind::kAbsolute);
  EXPECT_EQ(r.clamped_joints, (std::vector<int>{1, 4}));
  EXPECT_DOUBLE_EQ(r.applied_targets[1], hollieModel()->joints[1].lower);
  EXPECT_DOUBLE_EQ(r.applied_targets[4], hollieModel()->joints[4].upper);
  EXPECT_DOUBLE_EQ(r.applied_targets[0], 0.2);
}

TEST(Execute, RejectsBadTargetsAndLeavesTheWorldUnchanged) {
  auto world = makeWorld();
  world->reset({});
  world->execute(std::vector<double>{0.3, -0.2, 0.4, 0, 0.2, 0}, TargetKind::kAbsolute);
  const Observation before = world->observe();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::vector<double>> bad = {
      {0, 0, nan, 0, 0, 0}, {inf, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0}};
  for (const auto& t : bad) {
    for (auto kind : {TargetKind::kAbsolute, TargetKind::kDelta}) {
      try {
        world->execute(t, kind);
        ADD_FAILURE() << "accepted a bad target";
      } catch (const SimError& e) {
        EXPECT_EQ(e.code(), SimError::Code::kInvalidArgument);
      }
      expectSameObservation(before, world->observe());
    }
  }
}

TEST(Execute, BeforeResetIsAFailedPrecondition) {
  auto world = makeWorld();
  EXPECT_FALSE(world->hasReset());
  try {
    world->execute(std::vector<double>(6, 0.0), TargetKind::kAbsolute);
    FAIL();
  } catch (const SimError& e) {
    EXPECT_EQ(e.code(), SimError::Code::kFailedPrecondition);
  }
}

TEST(Execute, DeltaTargetsAddToThePose) {
  auto world = makeWorld();
  world->reset({});
  const std::vector<double> first = {0.4, -0.3, 0.5, 0.2, 0.3, -0.2};
  const StepResult a = world->execute(first, TargetKind::kAbsolute);
  const std::vector<double> delta = {-0.1, 0.1, 0.2, 0.0, -0.3, 0.5};
  const StepResult b = world->execute(delta, TargetKind::kDelta);
  for (int j = 0; j < 6; ++j) {
    EXPECT_DOUBLE_EQ(b.applied_targets[j], a.observation.q[j] + delta[j]);
    EXPECT_NEAR(b.observation.q[j], first[j] + delta[j], 3e-3);
  }
}

TEST(Execute, SeveralExecutesPerEpisodeCountAndAccumulateTime) {
  auto world = makeWorld();
  world->reset({});
  double total = 0;
  for (std::uint32_t k = 1; k <= 3; ++k) {
    const std::vector<double> q = {0.2 * k, -0.1 * k, 0.3 * k, 0, 0.1 * k, 0};
    const StepResult r = world->execute(q, TargetKind::kAbsolute);
    total += r.sim_time_s;
    EXPECT_EQ(r.observation.episode_step, k);
    EXPECT_NEAR(r.observation.sim_time_s, total, 1e-12);
    EXPECT_NEAR(r.distance, (r.observation.end_effector - r.observation.target).norm(), 1e-12);
  }
  const Observation o = world->reset({});
  EXPECT_EQ(o.episode_step, 0u);
  EXPECT_EQ(o.sim_time_s, 0.0);
  for (double q : o.q) EXPECT_EQ(q, 0.0);
}

TEST(Execute, VelocityLimitsOnlyWhenEnforced) {
  const std::vector<double> q = {0.0, -1.0, 0, 0, 0, 0};  // joint 2: 1 rad/s in the URDF
  auto fast = makeWorld();
  fast->reset({});
  const StepResult f = fast->execute(q, TargetKind::kAbsolute);
  auto scene = std::make_shared<SceneConfig>(*hollieScene());
  scene->physics.enforce_velocity_limits = true;
  SimWorld slow(hollieModel(), scene, {}, 1);
  slow.reset({});
  const StepResult s = slow.execute(q, TargetKind::kAbsolute);
  EXPECT_LT(f.sim_time_s, 0.6);
  EXPECT_GT(s.sim_time_s, 1.0);  // 1 rad at <= 1 rad/s
}

TEST(Options, ResolvedAndValidated) {
  const SceneConfig& scene = *hollieScene();
  const SessionOptions o = resolveOptions(scene, {});
  EXPECT_EQ(o.physics_rate_hz, 240.0);
  EXPECT_EQ(o.timeout_s, 5.0);
  EXPECT_EQ(o.default_target_mode, TargetMode::kWholeTable);
  for (double rate : {-1.0, 10.0, 1e6}) {
    SessionOptions bad;
    bad.physics_rate_hz = rate;
    EXPECT_THROW(resolveOptions(scene, bad), SimError) << rate;
  }
  SessionOptions bad;
  bad.timeout_s = 100;
  EXPECT_THROW(resolveOptions(scene, bad), SimError);
  EXPECT_THROW(SimWorld(hollieModel(), hollieScene(), bad, 1), SimError);
}

}  // namespace
}  // namespace reach::sim
