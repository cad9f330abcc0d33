// Local-model refinement (rl/local_refiner.h) on the toy arm's one-step map, whose outcome of an
// action is known exactly: the refined action must reach the goal far more precisely than the
// perturbed one it starts from, stay in bounds, and do nothing when off or without data.
#include "reach/rl/local_refiner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "reach/common/rng.h"
#include "reach/rl/toy_env.h"

namespace reach::rl {
namespace {

constexpr TransitionDims kDims{6, 2, 2};

// The toy arm's one-step outcome of a normalised action (ToyArmEnv::step).
Eigen::Vector2d outcome(const VecR& a) {
  const double pi = std::numbers::pi;
  const auto ee = ToyArmEnv::forwardKinematics(pi * a[0], 0.5 * pi * (a[1] + 1.0));
  return {ee[0], ee[1]};
}

// n one-step transitions with uniform random actions and their exact outcomes. With
// stall_share, that share of them stalled (in the reaching task: the arm met the table): they
// reached only part of the way toward their command, a part that jumps from one action to the
// next, and their outcome is that of the joints they reached. next_obs rows 0-1 hold the
// reached joints.
ReplayBuffer toyReplay(int n, std::uint64_t seed, double stall_share = 0) {
  ReplayBuffer rb(kDims, n);
  Rng rng(seed);
  for (int i = 0; i < n; ++i) {
    EpisodeBuffer ep(kDims);
    VecR o = VecR::Zero(6), ag = VecR::Zero(2), dg = VecR::Zero(2), a(2);
    a << static_cast<Real>(rng.uniform(-1, 1)), static_cast<Real>(rng.uniform(-1, 1));
    VecR next = VecR::Zero(6);
    next.head(2) = a;
    if (stall_share > 0 && rng.uniform() < stall_share) {
      next.head(2) *= static_cast<Real>(rng.uniform(0.5, 0.95));
    }
    ep.append(o, ag, dg, a, 0.0f, next, outcome(next.head(2)).cast<Real>(), true, false);
    rb.addEpisode(ep);
  }
  return rb;
}

RefineConfig on() {
  RefineConfig c;
  c.iterations = 3;
  c.neighbours = 16;
  return c;
}

struct Misses {
  double before = 0, after = 0;  // mean over the goals
};

// Refines actions that start ~2-5 cm off reachable goals drawn away from the joint limits.
Misses refinedMisses(LocalRefiner& refiner, const ReplayBuffer& rb, std::uint64_t seed) {
  Rng rng(seed);
  Misses m;
  const int goals = 200;
  for (int k = 0; k < goals; ++k) {
    VecR exact(2);
    exact << static_cast<Real>(rng.uniform(-0.8, 0.8)), static_cast<Real>(rng.uniform(-0.6, 0.6));
    const VecR goal = outcome(exact).cast<Real>();
    VecR a = exact;
    a[0] += static_cast<Real>(rng.uniform(-0.02, 0.02));
    a[1] += static_cast<Real>(rng.uniform(-0.02, 0.02));
    m.before += (outcome(a) - goal.cast<double>()).norm() / goals;
    refiner.refine(rb, goal, a);
    EXPECT_TRUE(a.allFinite());
    m.after += (outcome(a) - goal.cast<double>()).norm() / goals;
  }
  return m;
}

// The affine model's bias over its neighbourhood bounds the precision: 2.6 mm mean miss with
// 4000 transitions, 1.5 mm with 16000 (from 22 mm).
TEST(LocalRefiner, ReachesGoalsFarMorePreciselyThanTheActionItStartsFrom) {
  const ReplayBuffer rb = toyReplay(16000, 1);
  LocalRefiner refiner(2, 2, on());
  const Misses m = refinedMisses(refiner, rb, 2);
  std::printf("toy arm: mean miss %.4f m before refinement, %.5f m after\n", m.before, m.after);
  EXPECT_GT(m.before, 0.01);
  EXPECT_LT(m.after, m.before / 10);
}

// The later steps pick their neighbours from the first step's pool only while that provably
// gives a full scan's neighbours: the refined actions must equal those of a refiner that scans
// the whole replay at every step, with far fewer scans.
TEST(LocalRefiner, PoolOfTheFirstScanGivesTheFullScansNeighbours) {
  const ReplayBuffer rb = toyReplay(4000, 5);
  // The default pool (4 x neighbours) and a tight one that steps often leave (2 x; with it, a
  // pool used without the exactness check changes the actions).
  for (int candidates : {4, 2}) {
    RefineConfig pool = on(), every_step = on();
    pool.candidates = candidates;
    every_step.candidates = 0;
    LocalRefiner pooled(2, 2, pool), scanning(2, 2, every_step);
    Rng rng(6);
    const int goals = 300;
    for (int k = 0; k < goals; ++k) {
      VecR exact(2), goal(2), a(2), b(2);
      exact << static_cast<Real>(rng.uniform(-0.9, 0.9)), static_cast<Real>(rng.uniform(-0.9, 0.9));
      goal = outcome(exact).cast<Real>();
      a << exact[0] + static_cast<Real>(rng.uniform(-0.1, 0.1)),
          exact[1] + static_cast<Real>(rng.uniform(-0.1, 0.1));
      b = a;
      pooled.refine(rb, goal, a);
      scanning.refine(rb, goal, b);
      ASSERT_NEAR(a[0], b[0], 1e-6) << "candidates " << candidates << ", goal " << k;
      ASSERT_NEAR(a[1], b[1], 1e-6) << "candidates " << candidates << ", goal " << k;
    }
    std::printf("pool of %d x: %lld full scans for %d refinements (%lld scanning every step)\n",
                candidates, static_cast<long long>(pooled.fullScans()), goals,
                static_cast<long long>(scanning.fullScans()));
    EXPECT_GE(scanning.fullScans(), 2 * goals);  // at least one step and its judging fit
    if (candidates == 4) {
      EXPECT_LT(pooled.fullScans(), scanning.fullScans() / 2);
    }
  }
}

// A policy on the wrong branch (the base turned half a turn away: the hand on the far side of
// the shoulder) is decimetres off, beyond any local step. With restart, the replay's best
// outcome is refined too and wins; without, the action stays far off. Where the policy's action
// is already close, restart changes nothing that matters.
TEST(LocalRefiner, RestartFromTheReplaysBestOutcomeLeavesAWrongBranch) {
  const ReplayBuffer rb = toyReplay(16000, 7);
  RefineConfig restart = on();
  restart.restart = true;
  LocalRefiner plain(2, 2, on()), restarting(2, 2, restart);
  Rng rng(8);
  double plain_miss = 0, restart_miss = 0, near_plain = 0, near_restart = 0;
  const int goals = 100;
  for (int k = 0; k < goals; ++k) {
    VecR exact(2);
    exact << static_cast<Real>(rng.uniform(-0.4, 0.4)), static_cast<Real>(rng.uniform(-0.6, 0.6));
    const VecR goal = outcome(exact).cast<Real>();
    VecR far = exact;
    far[0] += 1.0f;  // the base half a turn away
    VecR a = far, b = far;
    plain.refine(rb, goal, a);
    restarting.refine(rb, goal, b);
    plain_miss += (outcome(a) - goal.cast<double>()).norm();
    restart_miss += (outcome(b) - goal.cast<double>()).norm();
    VecR c = exact, d = exact;
    c[1] += 0.02f;
    d[1] += 0.02f;
    plain.refine(rb, goal, c);
    restarting.refine(rb, goal, d);
    near_plain += (outcome(c) - goal.cast<double>()).norm();
    near_restart += (outcome(d) - goal.cast<double>()).norm();
  }
  std::printf("wrong branch: mean miss %.4f m refined, %.5f m with restart; near: %.5f / %.5f m\n",
              plain_miss / goals, restart_miss / goals, near_plain / goals, near_restart / goals);
  EXPECT_GT(plain_miss / goals, 0.2);
  EXPECT_LT(restart_miss / goals, 0.005);
  EXPECT_LT(near_restart, near_plain * 1.1);
}

RefineConfig contactFree() {
  RefineConfig c = on();
  c.contact_free = true;
  c.joints = {{0, 0.0, 1.0}, {1, 0.0, 1.0}};
  return c;
}

// Models of the commanded actions see the stalls as noise of centimetres; models of the free
// transitions alone see the smooth map.
TEST(LocalRefiner, ContactFreeModelsIgnoreTransitionsThatStalled) {
  const ReplayBuffer rb = toyReplay(16000, 11, 0.6);
  LocalRefiner plain(2, 2, on()), free(2, 2, contactFree());
  const double plain_miss = refinedMisses(plain, rb, 12).after,
               free_miss = refinedMisses(free, rb, 12).after;
  std::printf("60 %% stalled: mean miss %.5f m on every transition, %.5f m on the free ones\n",
              plain_miss, free_miss);
  EXPECT_LT(free_miss, 0.004);
  EXPECT_LT(free_miss, plain_miss / 4);
}

// A planar arm of three links (0.4, 0.3, 0.2 m; joint i at pi * a_i): one action dimension more
// than the goal's, as the reaching task has three more.
Eigen::Vector2d threeLinkOutcome(const VecR& a) {
  const double pi = std::numbers::pi;
  double angle = 0;
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  const double length[3] = {0.4, 0.3, 0.2};
  for (int j = 0; j < 3; ++j) {
    angle += pi * a[j];
    p += length[j] * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  return p;
}

// The redundancy a policy settles on: the third joint follows the first two.
Real onManifold(Real a0, Real a1) { return static_cast<Real>(0.3 * std::sin(2.0 * a0) + 0.2 * a1); }

// Refined exploration's replay: actions within 0.01 of the policy's choices, where a model of
// 64 neighbours spans far more than the distance to the nearest of them.
ReplayBuffer manifoldReplay(int n, std::uint64_t seed) {
  constexpr TransitionDims dims{6, 2, 3};
  ReplayBuffer rb(dims, n);
  Rng rng(seed);
  for (int i = 0; i < n; ++i) {
    EpisodeBuffer ep(dims);
    VecR o = VecR::Zero(6), ag = VecR::Zero(2), dg = VecR::Zero(2), a(3);
    a[0] = static_cast<Real>(rng.uniform(-0.8, 0.8));
    a[1] = static_cast<Real>(rng.uniform(-0.8, 0.8));
    a[2] = onManifold(a[0], a[1]);
    for (int k = 0; k < 3; ++k) a[k] += static_cast<Real>(0.01 * rng.normal());
    ep.append(o, ag, dg, a, 0.0f, o, threeLinkOutcome(a).cast<Real>(), true, false);
    rb.addEpisode(ep);
  }
  return rb;
}

// Through the nearest sample, the model's error is the curvature over the distance to it, not
// over the whole neighbourhood.
TEST(LocalRefiner, AnchoredModelRefinesCloserWhereTheReplayIsDenseNearSolutions) {
  const ReplayBuffer rb = manifoldReplay(16000, 13);
  RefineConfig fitted = on(), anchored = on();
  fitted.neighbours = anchored.neighbours = 64;
  anchored.anchor = true;
  LocalRefiner plain(3, 2, fitted), anchoring(3, 2, anchored);
  Rng rng(14);
  double plain_miss = 0, anchored_miss = 0;
  const int goals = 200;
  for (int k = 0; k < goals; ++k) {
    VecR exact(3);
    exact[0] = static_cast<Real>(rng.uniform(-0.7, 0.7));
    exact[1] = static_cast<Real>(rng.uniform(-0.7, 0.7));
    exact[2] = onManifold(exact[0], exact[1]);
    const VecR goal = threeLinkOutcome(exact).cast<Real>();
    VecR a = exact;
    for (int j = 0; j < 3; ++j) a[j] += static_cast<Real>(rng.uniform(-0.02, 0.02));
    VecR b = a;
    plain.refine(rb, goal, a);
    anchoring.refine(rb, goal, b);
    plain_miss += (threeLinkOutcome(a) - goal.cast<double>()).norm() / goals;
    anchored_miss += (threeLinkOutcome(b) - goal.cast<double>()).norm() / goals;
  }
  std::printf("three links: mean miss %.5f m fitted, %.5f m anchored\n", plain_miss, anchored_miss);
  EXPECT_LT(anchored_miss, plain_miss / 2);
}

TEST(LocalRefiner, UnreachableGoalKeepsTheActionInBounds) {
  const ReplayBuffer rb = toyReplay(4000, 3);
  LocalRefiner refiner(2, 2, on());
  VecR goal(2), a(2);
  goal << 5.0f, 5.0f;  // far outside the 1 m workspace
  a << 0.9f, -0.9f;
  refiner.refine(rb, goal, a);
  EXPECT_TRUE(a.allFinite());
  EXPECT_LE(a.cwiseAbs().maxCoeff(), 1.0f);
}

TEST(LocalRefiner, DoesNothingWhenOffOrWithoutEnoughData) {
  const ReplayBuffer big = toyReplay(4000, 4), small = toyReplay(40, 4);
  VecR goal(2), start(2);
  goal << 0.3f, 0.4f;
  start << 0.2f, 0.1f;
  VecR a = start;
  LocalRefiner(2, 2, RefineConfig{}).refine(big, goal, a);
  EXPECT_EQ(a, start);
  LocalRefiner(2, 2, on()).refine(small, goal, a);  // fewer than 4 x 16 transitions
  EXPECT_EQ(a, start);
  LocalRefiner(2, 2, on()).refine(big, goal, a);
  EXPECT_NE(a, start);
}

TEST(LocalRefiner, RejectsConfigurationsThatCannotFitAModel) {
  RefineConfig c = on();
  c.neighbours = 3;  // an affine model in 2 actions needs more than 3 points
  EXPECT_THROW(LocalRefiner(2, 2, c), std::invalid_argument);
  c = on();
  c.damping = 0;
  EXPECT_THROW(LocalRefiner(2, 2, c), std::invalid_argument);
  c.iterations = -1;
  EXPECT_THROW(LocalRefiner(2, 2, c), std::invalid_argument);
  c = on();
  c.candidates = -1;
  EXPECT_THROW(LocalRefiner(2, 2, c), std::invalid_argument);
  c = on();
  c.explore_fraction = 1.5;
  EXPECT_THROW(LocalRefiner(2, 2, c), std::invalid_argument);
  c = RefineConfig{};
  c.explore_fraction = 0.5;  // refined exploration needs refinement
  EXPECT_THROW(LocalRefiner(2, 2, c), std::invalid_argument);
  c = on();
  c.contact_free = true;  // without the joints to tell free from stalled
  EXPECT_THROW(LocalRefiner(2, 2, c), std::invalid_argument);
  c = contactFree();
  c.joints[1].scale = 0;
  EXPECT_THROW(LocalRefiner(2, 2, c), std::invalid_argument);
  c = contactFree();
  c.free_tolerance = 0;
  EXPECT_THROW(LocalRefiner(2, 2, c), std::invalid_argument);
  c = contactFree();
  c.joints[1].row = 6;  // past the toy's 6 observation rows: found at the first refinement
  VecR goal(2), a(2);
  goal << 0.3f, 0.4f;
  a << 0.2f, 0.1f;
  EXPECT_THROW(LocalRefiner(2, 2, c).refine(toyReplay(400, 9), goal, a), std::invalid_argument);
  c = RefineConfig{};  // off: nothing to validate
  c.neighbours = 0;
  EXPECT_NO_THROW(LocalRefiner(2, 2, c));
}

}  // namespace
}  // namespace reach::rl
