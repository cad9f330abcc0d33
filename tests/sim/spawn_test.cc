// Target spawn rules over many draws, seeded resets, and explicit-target validation.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

#include "reach/sim/sim_error.h"
#include "sim_fixture.h"

namespace reach::sim {
namespace {

using namespace testing;

double toBase(const Eigen::Vector3d& t) {
  const auto& s = hollieScene()->spawn;
  return std::hypot(t.x() - s.base_centre.x(), t.y() - s.base_centre.y());
}

TEST(Spawn, WholeTableStaysInBoundsAndOutOfTheBaseCircle) {
  auto world = makeWorld(9);
  const SpawnConfig& s = hollieScene()->spawn;
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d t =
        world->reset({.mode = TargetMode::kWholeTable, .target = std::nullopt}).target;
    ASSERT_GE(t.x(), s.x_min);
    ASSERT_LE(t.x(), s.x_max);
    ASSERT_GE(t.y(), s.y_min);
    ASSERT_LE(t.y(), s.y_max);
    ASSERT_GE(toBase(t), s.base_radius);
    ASSERT_DOUBLE_EQ(t.z(), 1.12);
    lo = lo.cwiseMin(t.head<2>());
    hi = hi.cwiseMax(t.head<2>());
  }
  // The draws cover the region (within 2 cm of every edge).
  EXPECT_LT(lo.x(), s.x_min + 0.02);
  EXPECT_GT(hi.x(), s.x_max - 0.02);
  EXPECT_LT(lo.y(), s.y_min + 0.02);
  EXPECT_GT(hi.y(), s.y_max - 0.02);
}

TEST(Spawn, HalfTableIsAnAnnulusSliceInFrontOfTheBase) {
  auto world = makeWorld(10);
  const SpawnConfig& s = hollieScene()->spawn;
  double r_lo = 1e9, r_hi = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d t =
        world->reset({.mode = TargetMode::kHalfTable, .target = std::nullopt}).target;
    ASSERT_GE(t.y(), s.half_y_min);
    ASSERT_LE(t.y(), s.half_y_max);
    ASSERT_GE(toBase(t), s.half_r_min);
    ASSERT_LE(toBase(t), s.half_r_max);
    r_lo = std::min(r_lo, toBase(t));
    r_hi = std::max(r_hi, toBase(t));
  }
  EXPECT_LT(r_lo, s.half_r_min + 0.01);
  EXPECT_GT(r_hi, s.half_r_max - 0.01);
}

TEST(Spawn, FixedAndDefaultModes) {
  auto world = makeWorld(11);
  const Eigen::Vector3d t =
      world->reset({.mode = TargetMode::kFixed, .target = std::nullopt}).target;
  EXPECT_TRUE(t.isApprox(Eigen::Vector3d(0.45, 0.40, 1.12)));
  SessionOptions o;
  o.default_target_mode = TargetMode::kFixed;
  auto fixed_default = makeWorld(11, o);
  EXPECT_TRUE(fixed_default->reset({}).target.isApprox(t));
  // Different seeds give different whole-table targets; the same seed the same.
  EXPECT_NE(makeWorld(1)->reset({}).target, makeWorld(2)->reset({}).target);
  EXPECT_EQ(makeWorld(3)->reset({}).target, makeWorld(3)->reset({}).target);
}

TEST(Spawn, ExplicitTargetRestsOnTheTable) {
  auto world = makeWorld();
  const Observation o =
      world->reset({.mode = TargetMode::kExplicit, .target = Eigen::Vector3d(0.1, -0.2, 7.0)});
  EXPECT_TRUE(o.target.isApprox(Eigen::Vector3d(0.1, -0.2, 1.12)));
  EXPECT_TRUE(o.cylinder.isApprox(o.target));
}

TEST(Spawn, ExplicitTargetValidated) {
  auto world = makeWorld();
  world->reset({.mode = TargetMode::kFixed, .target = std::nullopt});
  const Observation before = world->observe();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::optional<Eigen::Vector3d>> bad = {
      std::nullopt, Eigen::Vector3d(nan, 0, 1.12), Eigen::Vector3d(0, 2.0, 1.12),
      Eigen::Vector3d(-0.66, 0, 1.12)};
  for (const auto& t : bad) {
    try {
      world->reset({.mode = TargetMode::kExplicit, .target = t});
      ADD_FAILURE() << "accepted a bad explicit target";
    } catch (const SimError& e) {
      EXPECT_EQ(e.code(), SimError::Code::kInvalidArgument);
    }
    EXPECT_EQ(world->observe().flat(), before.flat());
  }
}

TEST(Spawn, ResetSeedFixesTheTargetWhateverTheSessionAndHistory) {
  auto fresh = makeWorld(21);
  auto used = makeWorld(22);
  for (int i = 0; i < 3; ++i) used->reset({});
  const std::array<double, 6> q{0.3, -0.2, 0.1, 0.0, 0.2, 0.0};
  used->execute(q, TargetKind::kAbsolute);
  for (const TargetMode mode : {TargetMode::kWholeTable, TargetMode::kHalfTable}) {
    const ResetSpec seeded{.mode = mode, .target = std::nullopt, .seed = 1234};
    const Eigen::Vector3d a = fresh->reset(seeded).target;
    const Eigen::Vector3d b = used->reset(seeded).target;
    EXPECT_EQ(a, b);
    const ResetSpec other{.mode = mode, .target = std::nullopt, .seed = 1235};
    EXPECT_NE(fresh->reset(other).target, a);
  }
}

TEST(Spawn, SeededResetLeavesTheSessionStreamAlone) {
  auto plain = makeWorld(23);
  auto mixed = makeWorld(23);
  const Eigen::Vector3d first = plain->reset({}).target;
  EXPECT_EQ(mixed->reset({}).target, first);
  mixed->reset({.mode = TargetMode::kDefault, .target = std::nullopt, .seed = 99});
  // The session's next own draw is the one it would have made without the seeded reset.
  EXPECT_EQ(mixed->reset({}).target, plain->reset({}).target);
}

TEST(Spawn, SeededDrawsKeepTheSpawnBounds) {
  auto world = makeWorld(24);
  const SpawnConfig& s = hollieScene()->spawn;
  for (std::uint64_t seed = 0; seed < 1000; ++seed) {
    const Eigen::Vector3d w =
        world->reset({.mode = TargetMode::kWholeTable, .target = std::nullopt, .seed = seed})
            .target;
    ASSERT_GE(w.x(), s.x_min);
    ASSERT_LE(w.x(), s.x_max);
    ASSERT_GE(w.y(), s.y_min);
    ASSERT_LE(w.y(), s.y_max);
    ASSERT_GE(toBase(w), s.base_radius);
    const Eigen::Vector3d h =
        world->reset({.mode = TargetMode::kHalfTable, .target = std::nullopt, .seed = seed}).target;
    ASSERT_GE(h.y(), s.half_y_min);
    ASSERT_LE(h.y(), s.half_y_max);
    ASSERT_GE(toBase(h), s.half_r_min);
    ASSERT_LE(toBase(h), s.half_r_max);
  }
}

}  // namespace
}  // namespace reach::sim
