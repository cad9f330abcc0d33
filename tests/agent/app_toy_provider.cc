#include "app_toy_provider.h"

#include <algorithm>
#include <cmath>

#include "reach/common/rng.h"

namespace reach::agent::testing {

TargetXyz scriptedTarget(std::uint64_t seed) {
  Rng rng(seed);
  const double x = rng.uniform(-0.4, 0.4);
  const double y = rng.uniform(-0.4, 0.4);
  return {x, y, 1.12};
}

std::unique_ptr<rl::VecGoalEnv> ToyProvider::makeEnv(const ExperimentConfig& c,
                                                     const EnvRequest& r) {
  ++made_;
  rl::ToyArmConfig cfg = config_;
  cfg.reward = rl::RewardFunction{*rl::parseRewardType(c.reward), c.curriculum.start};
  std::vector<std::unique_ptr<rl::GoalEnv>> envs;
  for (int i = 0; i < r.num_envs; ++i) {
    envs.push_back(std::make_unique<rl::ToyArmEnv>(cfg, r.seed + static_cast<std::uint64_t>(i)));
  }
  return std::make_unique<rl::SerialVecEnv>(std::move(envs));
}

TargetedEnv ToyProvider::makeTargetedEnv(const ExperimentConfig&, const EnvRequest& r) {
  auto env = std::make_unique<ScriptedReachEnv>(r.num_envs, rl::EnvSpec{6, 2, 2, 1});
  ScriptedReachEnv* raw = env.get();
  TargetedEnv t;
  t.env = std::move(env);
  t.set_targets = [raw](std::vector<TargetXyz> targets) { raw->setTargets(std::move(targets)); };
  return t;
}

void ScriptedReachEnv::reset(std::span<const std::uint8_t> mask,
                             std::span<const std::optional<std::uint64_t>> seeds,
                             rl::GoalObservationBatch& out) {
  current_.resize(n_);
  std::size_t next = 0;
  for (int i = 0; i < n_; ++i) {
    if (!mask[i]) continue;
    if (next < pending_.size()) {
      current_[i] = pending_[next++];
    } else if (seeds[i]) {
      current_[i] = scriptedTarget(*seeds[i]);
    } else {
      current_[i] = TargetXyz{0.3, 0.3, 1.12};
    }
    out.observation.col(i).setZero();
    out.achieved_goal.col(i).setZero();
    for (int k = 0; k < std::min(spec_.goal_dim, 3); ++k) {
      out.desired_goal(k, i) = static_cast<rl::Real>(current_[i][k]);
    }
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<long>(next));
}

void ScriptedReachEnv::step(const rl::ConstMatRef<rl::Real>&, rl::StepBatch& out) {
  ++steps_;
  for (int i = 0; i < n_; ++i) {
    const double d = std::fabs(current_[i][0]);
    out.distance(i) = static_cast<rl::Real>(d);
    out.reward(i) = static_cast<rl::Real>(reward_(d));
    out.terminated[i] = 0;
    out.truncated[i] = 1;
    out.success[i] = d < reward_.threshold;
    out.obs.observation.col(i).setZero();
    out.obs.achieved_goal.col(i).setZero();
    out.obs.desired_goal.col(i).setZero();
  }
}

}  // namespace reach::agent::testing
