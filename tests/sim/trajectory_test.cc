// ExecuteOptions::trajectory_rate_hz: the movement as the physics had it, for playback.
#include <gtest/gtest.h>

#include <cmath>

#include "reach/sim/sim_error.h"
#include "sim_fixture.h"

namespace reach::sim {
namespace {

using namespace testing;

const std::vector<double> kMove = {0.8, -0.4, 0.9, 0.0, 0.5, 0.0};

TEST(Trajectory, SamplesTheStartEveryIntervalAndTheEnd) {
  auto world = makeWorld();
  world->reset({});
  ExecuteOptions o;
  o.trajectory_rate_hz = 60.0;  // every 4th step at 240 Hz
  const StepResult r = world->execute(kMove, TargetKind::kAbsolute, o);
  ASSERT_TRUE(r.settled);
  const auto& tr = r.trajectory;
  ASSERT_GE(tr.size(), 3u);
  // The start: the arm at rest at q = 0.
  EXPECT_EQ(tr.front().t, 0.0);
  for (double q : tr.front().q) EXPECT_NEAR(q, 0.0, 1e-9);
  // Every 1/60 s, then the settled state, which is the step's observation.
  for (std::size_t k = 1; k + 1 < tr.size(); ++k) EXPECT_NEAR(tr[k].t, k / 60.0, 1e-12) << k;
  EXPECT_NEAR(tr.back().t, r.sim_time_s, 1e-12);
  EXPECT_EQ(tr.back().q, r.observation.q);
  EXPECT_EQ(tr.back().end_effector, r.observation.end_effector);
  EXPECT_EQ(tr.size(), r.physics_steps / 4 + 1 + (r.physics_steps % 4 ? 1 : 0));
  // The arm moves monotonically towards joint 1's target at the start of the movement.
  EXPECT_GT(tr[2].q[0], tr[1].q[0]);
}

TEST(Trajectory, RecordingDoesNotChangeThePhysics) {
  auto plain = makeWorld(), recorded = makeWorld();
  plain->reset({});
  recorded->reset({});
  ExecuteOptions o;
  o.trajectory_rate_hz = 240.0;
  const StepResult a = plain->execute(kMove, TargetKind::kAbsolute);
  const StepResult b = recorded->execute(kMove, TargetKind::kAbsolute, o);
  EXPECT_TRUE(a.trajectory.empty());
  EXPECT_EQ(a.observation.flat(), b.observation.flat());
  EXPECT_EQ(a.physics_steps, b.physics_steps);
  EXPECT_EQ(b.trajectory.size(), b.physics_steps + 1u);
}

TEST(Trajectory, RejectsRatesItCannotHonour) {
  SessionOptions long_timeout;
  long_timeout.timeout_s = 30.0;
  auto world = makeWorld(1, long_timeout);
  world->reset({});
  for (double bad : {-1.0, 241.0, std::nan(""), static_cast<double>(INFINITY)}) {
    ExecuteOptions o;
    o.trajectory_rate_hz = bad;
    EXPECT_THROW(world->execute(kMove, TargetKind::kAbsolute, o), SimError) << bad;
  }
  // 240 Hz over 30 s would be 7200 samples, more than kMaxTrajectorySamples.
  EXPECT_THROW(world->trajectoryInterval(240.0), SimError);
  EXPECT_EQ(world->trajectoryInterval(60.0), 4);
  EXPECT_EQ(world->trajectoryInterval(0.0), 0);
  // A rejected execute changed nothing.
  EXPECT_EQ(world->observe().episode_step, 0u);
}

}  // namespace
}  // namespace reach::sim
