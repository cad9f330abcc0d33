#pragma once
// Environment interfaces in the style of a Gymnasium goal env. Actions are normalised to
// [-1, 1]^n; the environment maps them to joint targets. GoalEnv is one episode at a time;
// VecGoalEnv steps N environments together (over gRPC: one session per environment) and is
// what the trainer drives. SerialVecEnv adapts a set of GoalEnvs.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "reach/rl/nn_types.h"
#include "reach/rl/reward.h"

namespace reach::rl {

struct EnvSpec {
  int obs_dim = 0;
  int goal_dim = 0;
  int action_dim = 0;
  int max_episode_steps = 1;  // truncation limit
  // A camera frame with each observation (RGB8, row-major): its size, 0 x 0 for none.
  int pixel_width = 0, pixel_height = 0;
  int pixel_bytes = 0;  // pixel_width * pixel_height * 3
};

struct GoalObservation {
  std::vector<double> observation, achieved_goal, desired_goal;
};

struct StepInfo {
  double distance = 0.0;
  bool success = false;
};

struct StepResult {
  GoalObservation obs;
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
  StepInfo info;
};

class GoalEnv {
 public:
  virtual ~GoalEnv() = default;
  virtual EnvSpec spec() const = 0;
  virtual GoalObservation reset(std::optional<std::uint64_t> seed = std::nullopt) = 0;
  virtual StepResult step(std::span<const double> action) = 0;
  // The curriculum moves the success threshold; rewards and info.success follow it.
  virtual void setRewardFunction(const RewardFunction& reward) = 0;
  virtual const RewardFunction& rewardFunction() const = 0;
  // Vectorised over goal columns, as HER needs.
  void computeReward(const ConstMatRef<Real>& achieved, const ConstMatRef<Real>& desired,
                     Real* rewards) const {
    rewardFunction().compute(achieved, desired, rewards);
  }
};

// Observations of N environments, one column each; with EnvSpec.pixel_bytes, each env's
// camera frame too (pixel_bytes each, env after env).
struct GoalObservationBatch {
  MatR observation, achieved_goal, desired_goal;
  std::vector<std::uint8_t> pixels;
  void resize(const EnvSpec& spec, int n);
};

struct StepBatch {
  GoalObservationBatch obs;
  VecR reward, distance;
  std::vector<std::uint8_t> terminated, truncated, success;
  // The env lost this episode in flight (e.g. its server went away): the transition is not
  // real, the trainer must discard the episode and reset the env.
  std::vector<std::uint8_t> dropped;
  // The step ended in contact with an obstacle (the reaching task: an arm link on the table);
  // 0 where the env does not tell.
  std::vector<std::uint8_t> touched;
  void resize(const EnvSpec& spec, int n);
  // Everything but the observation from another batch of the same size (a wrapper that
  // rewrites only the observation).
  void copyOutcomeFrom(const StepBatch& o) {
    reward = o.reward;
    distance = o.distance;
    terminated = o.terminated;
    truncated = o.truncated;
    success = o.success;
    dropped = o.dropped;
    touched = o.touched;
  }
};

class VecGoalEnv {
 public:
  virtual ~VecGoalEnv() = default;
  virtual EnvSpec spec() const = 0;
  virtual int numEnvs() const = 0;
  // Resets environment i where mask[i] != 0 (seeds[i] when set) and writes its column of out.
  virtual void reset(std::span<const std::uint8_t> mask,
                     std::span<const std::optional<std::uint64_t>> seeds,
                     GoalObservationBatch& out) = 0;
  // actions: action_dim x N. No auto-reset: the caller resets finished environments.
  virtual void step(const ConstMatRef<Real>& actions, StepBatch& out) = 0;
  virtual void setRewardFunction(const RewardFunction& reward) = 0;
  virtual const RewardFunction& rewardFunction() const = 0;
  // The seeds the caller will reset finished environments with after the next step() (one
  // per env), for an env that starts the next episodes within the step (GrpcVecEnv folds the
  // resets into the step's call): it must start them from these seeds, as reset() would. They
  // apply to that one step only.
  virtual void setNextResetSeeds(std::span<const std::uint64_t> /*seeds*/) {}
};

// The base of wrappers that change part of an env (its observation, its actions): whatever
// a wrapper does not override goes to the wrapped env.
class VecEnvWrapper : public VecGoalEnv {
 public:
  explicit VecEnvWrapper(std::unique_ptr<VecGoalEnv> inner) : inner_(std::move(inner)) {}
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
  void setRewardFunction(const RewardFunction& reward) override {
    inner_->setRewardFunction(reward);
  }
  const RewardFunction& rewardFunction() const override { return inner_->rewardFunction(); }
  void setNextResetSeeds(std::span<const std::uint64_t> seeds) override {
    inner_->setNextResetSeeds(seeds);
  }
  VecGoalEnv& inner() { return *inner_; }

 protected:
  std::unique_ptr<VecGoalEnv> inner_;
};

class SerialVecEnv final : public VecGoalEnv {
 public:
  explicit SerialVecEnv(std::vector<std::unique_ptr<GoalEnv>> envs);
  EnvSpec spec() const override { return envs_.front()->spec(); }
  int numEnvs() const override { return static_cast<int>(envs_.size()); }
  void reset(std::span<const std::uint8_t> mask,
             std::span<const std::optional<std::uint64_t>> seeds,
             GoalObservationBatch& out) override;
  void step(const ConstMatRef<Real>& actions, StepBatch& out) override;
  void setRewardFunction(const RewardFunction& reward) override;
  const RewardFunction& rewardFunction() const override { return envs_.front()->rewardFunction(); }
  GoalEnv& env(int i) { return *envs_[i]; }

 private:
  std::vector<std::unique_ptr<GoalEnv>> envs_;
  std::vector<double> action_;
};

}  // namespace reach::rl
