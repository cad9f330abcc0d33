#pragma once
// What a latent agent observes: each episode's first top-view frame goes through the
// autoencoder's encoder, and the observation becomes [end effector xyz, q1..q6, latent]
// (the target's position, rows 3..5 of the Reach layout, left out). The goals pass through
// unchanged: the environment's rewards and distances come from them, but an agent built
// with actor_goal_input = false (rl/off_policy.h) never sees the desired one.
#include <memory>
#include <vector>

#include "reach/agent/image_target_env.h"
#include "reach/rl/env.h"
#include "reach/vision/feature_point_autoencoder.h"

namespace reach::agent {

class LatentObservationEnv final : public rl::VecEnvWrapper {
 public:
  // encoder: max_batch >= the env's numEnvs().
  LatentObservationEnv(std::unique_ptr<rl::VecGoalEnv> inner, FrameOf frames,
                       std::shared_ptr<vision::FeaturePointAutoencoder> encoder);

  rl::EnvSpec spec() const override { return spec_; }
  void reset(std::span<const std::uint8_t> mask,
             std::span<const std::optional<std::uint64_t>> seeds,
             rl::GoalObservationBatch& out) override;
  void step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) override;

 private:
  // out's observation column i from the inner one and env i's latent.
  void write(int i, const rl::MatR& inner_obs, rl::MatR& out_obs) const;
  void copyGoals(int i, const rl::GoalObservationBatch& from, rl::GoalObservationBatch& to) const;

  FrameOf frames_;
  std::shared_ptr<vision::FeaturePointAutoencoder> encoder_;
  rl::EnvSpec spec_;
  rl::GoalObservationBatch inner_obs_;
  rl::StepBatch inner_step_;
  rl::MatR latent_;  // latent size x envs
  std::vector<int> encoded_;
};

}  // namespace reach::agent
