// What the physical simulation allows a perfect policy: joint targets found by numerical
// inverse kinematics on the model (damped least squares from random starts within A3's
// bounds, links kept 3 cm above the table) are executed in Bullet at the default
// experiment's 120 Hz. The learner's precision, not the simulation's, is what limits the
// trained agents (their bulk error is ~1 cm).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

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

// The paper's TD3 A1 rows reach 0.975-0.985 at 15 cm. With joints 4-6 at 0, A1 poses (a grid
// over joints 1-3, 2.4 degree steps) come within 15 cm of 98.5 % of spawned targets if the arm
// may pass through the table (the paper's best A1 row: 0.985), of 97.8 % if its link frames
// may sink to the original's collision line (z 1.03, 3 cm into the top), and of 96.2 % while
// they stay above the top: the targets near the base need the arm through the table. Our A1
// agents reach 96.1-97.1 % of the evaluation targets, at this ceiling.
TEST(Reachability, JointsOneToThreeCannotReachEveryTargetAboveTheTable) {
  constexpr int kSteps = 75;
  constexpr double kOriginalCollisionLine = 1.03;
  std::vector<Eigen::Vector3d> any, above_line, clear;
  for (int a = 0; a < kSteps; ++a) {
    for (int b = 0; b < kSteps; ++b) {
      for (int c = 0; c < kSteps; ++c) {
        const double t = 1.0 / (kSteps - 1);
        const Joints q = {-kPi / 2 + kPi * a * t, -kPi / 2 * (1 - b * t), kPi * c * t, 0, 0, 0};
        const FkResult fk = hollieFk(q);
        const double lowest = lowestPoint(fk);
        any.push_back(fk.tool.translation());
        if (lowest > kOriginalCollisionLine) above_line.push_back(fk.tool.translation());
        if (lowest > kTableTop) clear.push_back(fk.tool.translation());
      }
    }
  }
  auto within = [](const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& target,
                   double radius) {
    for (const auto& p : points) {
      if ((p - target).squaredNorm() < radius * radius) return true;
    }
    return false;
  };
  auto world = makeWorld(1);
  constexpr int kTargets = 2000;
  int any_15 = 0, line_15 = 0, clear_15 = 0, clear_20 = 0;
  for (int e = 0; e < kTargets; ++e) {
    ResetSpec spec;
    spec.seed = 5000 + e;
    const Eigen::Vector3d target = world->reset(spec).target;
    any_15 += within(any, target, 0.15);
    line_15 += within(above_line, target, 0.15);
    clear_15 += within(clear, target, 0.15);
    clear_20 += within(clear, target, 0.20);
  }
  const double n = kTargets;
  std::printf(
      "A1 within 15 cm: %.3f through the table, %.3f down to z 1.03, %.3f above the top "
      "(20 cm: %.3f)\n",
      any_15 / n, line_15 / n, clear_15 / n, clear_20 / n);
  // Measured: 0.985, 0.978, 0.962 (20 cm: 0.996).
  EXPECT_GE(any_15 / n, 0.98);
  EXPECT_LT(clear_15 / n, 0.975) << "the paper's 15 cm rates would then be reachable here";
  EXPECT_GE(clear_20 / n, 0.99);
}

// The arm cannot be longer than its segments: shoulder to elbow, elbow to wrist, wrist to
// tool point (0.915 m). Spawned targets beyond that plus 2 cm are missed by more than 2 cm
// by any policy, so no evaluation can expect 99 % within 2 cm (the stretch aim).
TEST(Reachability, TheTablesFarCornersLieBeyondTheArmsLength) {
  const FkResult zero = hollieFk(Joints{});
  const Eigen::Vector3d shoulder = zero.link_frames[2].translation();
  const Eigen::Vector3d elbow = zero.link_frames[3].translation();
  const Eigen::Vector3d wrist = zero.link_frames[5].translation();
  const double length =
      (elbow - shoulder).norm() + (wrist - elbow).norm() + (zero.tool.translation() - wrist).norm();
  EXPECT_NEAR(length, 0.915, 0.002);  // facts: 0.35 + 0.305 + 0.10 + 0.16
  auto world = makeWorld(1);
  constexpr int kTargets = 20000;
  int beyond_1cm = 0, beyond_2cm = 0;
  for (int e = 0; e < kTargets; ++e) {
    ResetSpec spec;
    spec.seed = 90000 + e;
    const double miss = (world->reset(spec).target - shoulder).norm() - length;
    beyond_1cm += miss > 0.01;
    beyond_2cm += miss > 0.02;
  }
  const double n = kTargets;
  std::printf("arm length %.4f m; best possible success: 1 cm %.4f, 2 cm %.4f\n", length,
              1 - beyond_1cm / n, 1 - beyond_2cm / n);
  // Measured: 1 cm 0.983, 2 cm 0.987 (the 500 evaluation targets: 0.980, 0.984).
  EXPECT_LT(1 - beyond_2cm / n, 0.99);
  EXPECT_GT(1 - beyond_2cm / n, 0.985);
}

}  // namespace
}  // namespace reach::sim::testing
