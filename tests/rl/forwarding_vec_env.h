#pragma once
// A VecGoalEnv that forwards to a SerialVecEnv; tests derive from it to inject failures
// (dropped episodes, a step that throws) into an otherwise real environment.
#include <memory>

#include "reach/rl/env.h"

namespace reach::rl {

class ForwardingVecEnv : public VecGoalEnv {
 public:
  explicit ForwardingVecEnv(std::unique_ptr<SerialVecEnv> inner) : inner_(std::move(inner)) {}
  EnvSpec spec() const override { return inner_->spec(); }
  int numEnvs() const override { return inner_->numEnvs(); }
  void reset(std::span<const std::uint8_t> mask,
             std::span<const std::optional<std::uint64_t>> seeds,
             GoalObservationBatch& out) override {
    inner_->reset(mask, seeds, out);
  }
  void step(const ConstMatRef<Real>& actions, StepBatch& out) override {
    inner_->step(actions, out);
  }
  void setRewardFunction(const RewardFunction& r) override { inner_->setRewardFunction(r); }
  const RewardFunction& rewardFunction() const override { return inner_->rewardFunction(); }

 private:
  std::unique_ptr<SerialVecEnv> inner_;
};

}  // namespace reach::rl
