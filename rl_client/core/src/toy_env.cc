#include "reach/rl/toy_env.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace reach::rl {
namespace {

constexpr double kLink = 0.5;
constexpr double kPi = std::numbers::pi;
constexpr double kStepRad = 0.25;

}  // namespace

ToyArmEnv::ToyArmEnv(ToyArmConfig config, std::uint64_t seed) : config_(config), rng_(seed) {}

EnvSpec ToyArmEnv::spec() const {
  return EnvSpec{6, 2, 2, config_.one_step ? 1 : config_.max_steps};
}

std::array<double, 2> ToyArmEnv::forwardKinematics(double q1, double q2) {
  return {kLink * std::cos(q1) + kLink * std::cos(q1 + q2),
          kLink * std::sin(q1) + kLink * std::sin(q1 + q2)};
}

GoalObservation ToyArmEnv::reset(std::optional<std::uint64_t> seed) {
  if (seed) rng_.reseed(*seed);
  // Uniform over the annulus (area-weighted radius).
  const double r0 = config_.min_goal_radius, r1 = config_.max_goal_radius;
  const double r = std::sqrt(rng_.uniform(r0 * r0, r1 * r1));
  const double phi = rng_.uniform(-kPi, kPi);
  goal_ = {r * std::cos(phi), r * std::sin(phi)};
  q_ = {0.0, 0.0};
  t_ = 0;
  return observe();
}

GoalObservation ToyArmEnv::observe() const {
  const auto ee = forwardKinematics(q_[0], q_[1]);
  GoalObservation o;
  o.achieved_goal = {ee[0], ee[1]};
  o.desired_goal = {goal_[0], goal_[1]};
  o.observation = {ee[0], ee[1], goal_[0], goal_[1], q_[0], q_[1]};
  return o;
}

StepResult ToyArmEnv::step(std::span<const double> action) {
  const double a0 = std::clamp(action[0], -1.0, 1.0), a1 = std::clamp(action[1], -1.0, 1.0);
  if (config_.one_step) {
    q_ = {a0 * kPi, 0.5 * (a1 + 1.0) * kPi};
  } else {
    q_[0] = std::clamp(q_[0] + kStepRad * a0, -kPi, kPi);
    q_[1] = std::clamp(q_[1] + kStepRad * a1, 0.0, kPi);
  }
  ++t_;
  StepResult r;
  r.obs = observe();
  const double d = std::hypot(r.obs.achieved_goal[0] - goal_[0], r.obs.achieved_goal[1] - goal_[1]);
  r.info.distance = d;
  r.info.success = d < config_.reward.threshold;
  r.reward = config_.reward(d);
  // One-step episodes end after their only step: terminal, nothing to bootstrap from.
  r.terminated = config_.one_step || r.info.success;
  r.truncated = !r.terminated && t_ >= config_.max_steps;
  return r;
}

}  // namespace reach::rl
