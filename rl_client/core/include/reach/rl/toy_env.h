#pragma once
// In-process test environment: a planar two-link arm (links 0.5 m) whose end effector must
// reach a random goal in its workspace. The observation mirrors the Reach layout: end effector
// xy, goal xy, two joint angles. One-step variant: the action is the pair of joint targets
// (q1 in [-pi, pi], q2 in [0, pi], elbow on one side so inverse kinematics is unique), like the
// paper's episodes. Multi-step variant: the action moves the joints by up to 0.25 rad per step
// from q = 0 and the episode ends on success or after max_steps.
#include <array>

#include "reach/common/rng.h"
#include "reach/rl/env.h"

namespace reach::rl {

struct ToyArmConfig {
  bool one_step = true;
  int max_steps = 10;
  RewardFunction reward{RewardType::kDense, 0.05};
  double min_goal_radius = 0.2, max_goal_radius = 0.95;
};

class ToyArmEnv final : public GoalEnv {
 public:
  explicit ToyArmEnv(ToyArmConfig config = {}, std::uint64_t seed = 0);
  EnvSpec spec() const override;
  GoalObservation reset(std::optional<std::uint64_t> seed = std::nullopt) override;
  StepResult step(std::span<const double> action) override;
  void setRewardFunction(const RewardFunction& reward) override { config_.reward = reward; }
  const RewardFunction& rewardFunction() const override { return config_.reward; }

  static std::array<double, 2> forwardKinematics(double q1, double q2);

 private:
  GoalObservation observe() const;
  ToyArmConfig config_;
  Rng rng_;
  std::array<double, 2> q_{}, goal_{};
  int t_ = 0;
};

}  // namespace reach::rl
