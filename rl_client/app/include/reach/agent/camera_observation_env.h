#pragma once
// What an agent that sees the camera observes: the observation becomes [end effector xyz,
// q1..q6], the target's position (rows 3..5 of the Reach layout) left out, followed by the
// latent of each episode's first top-view frame when an encoder is given
// (observation.source latent), and with that frame itself, downsampled, as the
// observation's pixels when pixel_downsample > 0 (observation.source pixels). The goals pass
// through unchanged: the environment's rewards and distances come from them, but an agent
// built with actor_goal_input = false (rl/off_policy.h) never sees the desired one.
#include <memory>
#include <vector>

#include "reach/agent/image_target_env.h"
#include "reach/rl/env.h"
#include "reach/vision/feature_point_autoencoder.h"

namespace reach::agent {

struct CameraObservation {
  std::shared_ptr<vision::FeaturePointAutoencoder> encoder;  // max_batch >= numEnvs()
  int pixel_downsample = 0;               // block-mean factor of the frame in pixels; 0: no pixels
  int frame_width = 0, frame_height = 0;  // the camera's (needed for pixels)
};

class CameraObservationEnv final : public rl::VecEnvWrapper {
 public:
  // Throws std::invalid_argument when neither a latent nor pixels are asked for.
  CameraObservationEnv(std::unique_ptr<rl::VecGoalEnv> inner, FrameOf frames,
                       CameraObservation what);

  rl::EnvSpec spec() const override { return spec_; }
  void reset(std::span<const std::uint8_t> mask,
             std::span<const std::optional<std::uint64_t>> seeds,
             rl::GoalObservationBatch& out) override;
  void step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) override;

 private:
  // out's observation column i from the inner one and env i's latent.
  void write(int i, const rl::MatR& inner_obs, rl::MatR& out_obs) const;
  void copyGoals(int i, const rl::GoalObservationBatch& from, rl::GoalObservationBatch& to) const;
  void encode(std::span<const std::uint8_t> mask);
  void downsample(const vision::Frame& f, std::uint8_t* out) const;

  FrameOf frames_;
  CameraObservation what_;
  rl::EnvSpec spec_;
  int latent_size_ = 0;
  rl::GoalObservationBatch inner_obs_;
  rl::StepBatch inner_step_;
  rl::MatR latent_;                   // latent size x envs
  std::vector<std::uint8_t> pixels_;  // each env's episode frame, downsampled
  std::vector<int> encoded_;
};

}  // namespace reach::agent
