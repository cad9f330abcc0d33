// What the physical simulation allows a perfect policy: joint targets found by numerical
// inverse kinematics on the model (damped least squares from random starts within A3's
// bounds, links kept 3 cm above the table) are executed in Bullet at the default
// experiment's 120 Hz. The learner's precision, not the simulation's, is what limits the
// trained agents (their bulk error is ~1 cm).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <numbers>

#include "reach/common/rng.h"
#include "sim_fixture.h"

namespace reach::sim::testing {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::array<double, 6> kLow = {-kPi / 2, -2 * kPi / 3, 0, -kPi / 2, 0, -kPi};
constexpr std::array<double, 6> kHigh = {kPi / 2, 0, 3 * kPi / 4, kPi / 2, kPi / 2, kPi};
constexpr double kTableTop = 1.0625;

using Joints = std::array<double, 6>;

Eigen::Vector3d tool(const Joints& q) { return hollieFk(q).tool.translation(); }

// Damped least squares steps with a finite-difference Jacobian, clamped to the bounds.
void descend(const Eigen::Vector3d& target, Joints& q) {
  for (int it = 0; it < 60; ++it) {
    const Eigen::Vector3d p = tool(q);
    Eigen::Matrix<double, 3, 6> jac;
    for (int i = 0; i < 6; ++i) {
      Joints moved = q;
      moved[i] += 1e-6;
      jac.col(i) = (tool(moved) - p) / 1e-6;
    }
    const Eigen::Matrix3d damped = jac * jac.transpose() + 1e-4 * Eigen::Matrix3d::Identity();
    const Eigen::Matrix<double, 6, 1> dq = jac.transpose() * damped.ldlt().solve(target - p);
    for (int i = 0; i < 6; ++i) q[i] = std::clamp(q[i] + dq[i], kLow[i], kHigh[i]);
  }
}

// The best of `starts` descents whose links all stay 3 cm above the table; its model error.
double solveIk(const Eigen::Vector3d& target, Rng& rng, int starts, Joints& best) {
  double best_error = 1e9;
  for (int s = 0; s < starts; ++s) {
    Joints q;
    for (int i = 0; i < 6; ++i) q[i] = rng.uniform(kLow[i], kHigh[i]);
    descend(target, q);
    const FkResult fk = hollieFk(q);
    if (lowestPoint(fk) < kTableTop + 0.03) continue;
    const double error = (fk.tool.translation() - target).norm();
    if (error < best_error) {
      best_error = error;
      best = q;
    }
  }
  return best_error;
}

TEST(Reachability, InverseKinematicsSolutionsLandWithinMillimetresOnThePhysicalSim) {
  SessionOptions options;
  options.physics_rate_hz = 120;
  auto world = makeWorld(1, options);
  Rng rng(5);
  constexpr int kTargets = 100;
  int within_2mm = 0, reachable = 0;
  double physical_sum = 0;
  for (int e = 0; e < kTargets; ++e) {
    ResetSpec spec;
    spec.seed = 1000 + e;
    const Eigen::Vector3d target = world->reset(spec).target;
    Joints q{};
    const double model_error = solveIk(target, rng, 30, q);
    if (model_error > 0.002) continue;  // the table's far corners are out of reach
    ++reachable;
    const double d = world->execute(q, TargetKind::kAbsolute).distance;
    within_2mm += d < 0.002;
    physical_sum += d;
  }
  const double physical_mean = physical_sum / reachable;
  std::printf(
      "reachable within 2 mm by the model: %d of %d; on the physical sim %d of them "
      "within 2 mm, mean %.5f m\n",
      reachable, kTargets, within_2mm, physical_mean);
  // Measured: 99 of 100; 97 within 2 mm (two settle up to 9 mm off), mean 0.0001 m.
  EXPECT_GE(reachable, 95);
  EXPECT_GE(within_2mm, reachable - 3);
  EXPECT_LT(physical_mean, 0.001);
}

}  // namespace
}  // namespace reach::sim::testing
