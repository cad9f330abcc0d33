#include "reach/agent/latent_observation_env.h"

#include <stdexcept>

#include "reach/common/observation_layout.h"

namespace reach::agent {
namespace {

constexpr int kJoints = kObservationSize - kJointOffset;
constexpr int kKept = kGoalSize + kJoints;  // end effector and joints

}  // namespace

LatentObservationEnv::LatentObservationEnv(std::unique_ptr<rl::VecGoalEnv> inner, FrameOf frames,
                                           std::shared_ptr<vision::FeaturePointAutoencoder> encoder)
    : VecEnvWrapper(std::move(inner)), frames_(std::move(frames)), encoder_(std::move(encoder)) {
  if (!inner_ || !frames_ || !encoder_) {
    throw std::invalid_argument("LatentObservationEnv needs an env, its frames and an encoder");
  }
  const rl::EnvSpec in = inner_->spec();
  if (in.obs_dim != kObservationSize) {
    throw std::invalid_argument("LatentObservationEnv: the env's observation is not Reach's");
  }
  const int n = inner_->numEnvs();
  if (encoder_->maxBatch() < n) {
    throw std::invalid_argument("LatentObservationEnv: the encoder's batch is below the envs'");
  }
  spec_ = in;
  spec_.obs_dim = kKept + encoder_->latentSize();
  inner_obs_.resize(in, n);
  inner_step_.resize(in, n);
  latent_ = rl::MatR::Zero(encoder_->latentSize(), n);
  encoded_.reserve(n);
}

void LatentObservationEnv::write(int i, const rl::MatR& inner_obs, rl::MatR& out_obs) const {
  out_obs.col(i).head(kGoalSize) = inner_obs.col(i).segment(kAchievedGoalOffset, kGoalSize);
  out_obs.col(i).segment(kGoalSize, kJoints) = inner_obs.col(i).segment(kJointOffset, kJoints);
  out_obs.col(i).tail(latent_.rows()) = latent_.col(i);
}

void LatentObservationEnv::copyGoals(int i, const rl::GoalObservationBatch& from,
                                     rl::GoalObservationBatch& to) const {
  to.achieved_goal.col(i) = from.achieved_goal.col(i);
  to.desired_goal.col(i) = from.desired_goal.col(i);
}

void LatentObservationEnv::reset(std::span<const std::uint8_t> mask,
                                 std::span<const std::optional<std::uint64_t>> seeds,
                                 rl::GoalObservationBatch& out) {
  inner_->reset(mask, seeds, inner_obs_);
  encoded_.clear();
  for (int i = 0; i < inner_->numEnvs(); ++i) {
    if (!mask[i]) continue;
    const vision::Frame& f = frames_(i);
    const auto& c = encoder_->config();
    if (f.view.width != c.width || f.view.height != c.height) {
      throw std::runtime_error("camera frames of " + std::to_string(f.view.width) + "x" +
                               std::to_string(f.view.height) + "; the autoencoder was trained on " +
                               std::to_string(c.width) + "x" + std::to_string(c.height));
    }
    encoder_->setInput(static_cast<int>(encoded_.size()), f.rgb.data());
    encoded_.push_back(i);
  }
  if (!encoded_.empty()) {
    const int n = static_cast<int>(encoded_.size());
    encoder_->encode(n);
    const auto z = encoder_->latent(n);
    for (int b = 0; b < n; ++b) latent_.col(encoded_[b]) = z.col(b);
  }
  for (int i = 0; i < inner_->numEnvs(); ++i) {
    if (!mask[i]) continue;
    write(i, inner_obs_.observation, out.observation);
    copyGoals(i, inner_obs_, out);
  }
}

void LatentObservationEnv::step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) {
  inner_->step(actions, inner_step_);
  // No frame after a step: the episode's latent stays what its first frame showed.
  for (int i = 0; i < inner_->numEnvs(); ++i) {
    write(i, inner_step_.obs.observation, out.obs.observation);
    copyGoals(i, inner_step_.obs, out.obs);
  }
  out.reward = inner_step_.reward;
  out.distance = inner_step_.distance;
  out.terminated = inner_step_.terminated;
  out.truncated = inner_step_.truncated;
  out.success = inner_step_.success;
  out.dropped = inner_step_.dropped;
}

}  // namespace reach::agent
