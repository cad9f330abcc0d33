#pragma once
// Test environments for the app: the toy arm behind EnvProvider (the action-space names of
// the stages are ignored: the toy arm always has two joints), and a scripted env whose
// final distance is a known function of the target, for evaluation arithmetic.
#include <memory>
#include <vector>

#include "reach/agent/env_provider.h"
#include "reach/rl/toy_env.h"

namespace reach::agent::testing {

class ToyProvider final : public EnvProvider {
 public:
  explicit ToyProvider(rl::ToyArmConfig config = {}) : config_(config) {}
  std::unique_ptr<rl::VecGoalEnv> makeEnv(const ExperimentConfig& c, const EnvRequest& r) override;
  TargetedEnv makeTargetedEnv(const ExperimentConfig& c, const EnvRequest& r) override;
  int goalOffsetInObs() const override { return 2; }
  int envsMade() const { return made_; }

 private:
  rl::ToyArmConfig config_;
  int made_ = 0;
};

// The target ScriptedReachEnv resets onto for a reset seed (a stand-in for the server's
// draw; any deterministic function of the seed does).
TargetXyz scriptedTarget(std::uint64_t seed);

// One-step env of the given sizes whose desired goal is the target (its first goal_dim
// coordinates; explicit targets first, else scriptedTarget(seed)) and whose distance
// reached is |target x| whatever the action.
class ScriptedReachEnv final : public rl::VecGoalEnv {
 public:
  ScriptedReachEnv(int num_envs, rl::EnvSpec spec) : n_(num_envs), spec_(spec) {}
  rl::EnvSpec spec() const override { return spec_; }
  int numEnvs() const override { return n_; }
  void reset(std::span<const std::uint8_t> mask,
             std::span<const std::optional<std::uint64_t>> seeds,
             rl::GoalObservationBatch& out) override;
  void step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) override;
  void setRewardFunction(const rl::RewardFunction& reward) override { reward_ = reward; }
  const rl::RewardFunction& rewardFunction() const override { return reward_; }
  void setTargets(std::vector<TargetXyz> targets) { pending_ = std::move(targets); }
  int steps() const { return steps_; }

 private:
  int n_;
  rl::EnvSpec spec_;
  rl::RewardFunction reward_;
  std::vector<TargetXyz> pending_, current_;
  int steps_ = 0;
};

}  // namespace reach::agent::testing
