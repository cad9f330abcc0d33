#include "reach/agent/camera_observation_env.h"

#include <algorithm>
#include <stdexcept>

#include "reach/common/observation_layout.h"

namespace reach::agent {
namespace {

constexpr int kJoints = kObservationSize - kJointOffset;
constexpr int kKept = kGoalSize + kJoints;  // end effector and joints

std::string sizeOf(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

CameraObservationEnv::CameraObservationEnv(std::unique_ptr<rl::VecGoalEnv> inner, FrameOf frames,
                                           CameraObservation what)
    : VecEnvWrapper(std::move(inner)), frames_(std::move(frames)), what_(std::move(what)) {
  if (!inner_ || !frames_ || (!what_.encoder && what_.pixel_downsample <= 0)) {
    throw std::invalid_argument(
        "CameraObservationEnv needs an env, its frames and an encoder or pixels");
  }
  const rl::EnvSpec in = inner_->spec();
  if (in.obs_dim != kObservationSize) {
    throw std::invalid_argument("CameraObservationEnv: the env's observation is not Reach's");
  }
  const int n = inner_->numEnvs();
  if (what_.encoder && what_.encoder->maxBatch() < n) {
    throw std::invalid_argument("CameraObservationEnv: the encoder's batch is below the envs'");
  }
  latent_size_ = what_.encoder ? what_.encoder->latentSize() : 0;
  spec_ = in;
  spec_.obs_dim = kKept + latent_size_;
  if (what_.pixel_downsample > 0) {
    const int d = what_.pixel_downsample;
    if (what_.frame_width < d || what_.frame_height < d || what_.frame_width % d ||
        what_.frame_height % d) {
      throw std::invalid_argument("CameraObservationEnv: the downsampling must divide the frame");
    }
    spec_.pixel_width = what_.frame_width / d;
    spec_.pixel_height = what_.frame_height / d;
    spec_.pixel_bytes = spec_.pixel_width * spec_.pixel_height * 3;
    pixels_.assign(static_cast<std::size_t>(n) * spec_.pixel_bytes, 0);
  }
  inner_obs_.resize(in, n);
  inner_step_.resize(in, n);
  latent_ = rl::MatR::Zero(latent_size_, n);
  encoded_.reserve(n);
}

void CameraObservationEnv::write(int i, const rl::MatR& inner_obs, rl::MatR& out_obs) const {
  out_obs.col(i).head(kGoalSize) = inner_obs.col(i).segment(kAchievedGoalOffset, kGoalSize);
  out_obs.col(i).segment(kGoalSize, kJoints) = inner_obs.col(i).segment(kJointOffset, kJoints);
  if (latent_size_ > 0) out_obs.col(i).tail(latent_size_) = latent_.col(i);
}

void CameraObservationEnv::copyGoals(int i, const rl::GoalObservationBatch& from,
                                     rl::GoalObservationBatch& to) const {
  to.achieved_goal.col(i) = from.achieved_goal.col(i);
  to.desired_goal.col(i) = from.desired_goal.col(i);
}

void CameraObservationEnv::downsample(const vision::Frame& f, std::uint8_t* out) const {
  if (f.view.width != what_.frame_width || f.view.height != what_.frame_height) {
    throw std::runtime_error("camera frames of " + sizeOf(f.view.width, f.view.height) +
                             ", expected " + sizeOf(what_.frame_width, what_.frame_height));
  }
  const int d = what_.pixel_downsample, area = d * d;
  vision::forEachBlockSum(f.rgb.data(), f.view.width, f.view.height, d, [&](int i, int sum) {
    out[i] = static_cast<std::uint8_t>((sum + area / 2) / area);
  });
}

void CameraObservationEnv::encode(std::span<const std::uint8_t> mask) {
  encoded_.clear();
  const auto& c = what_.encoder->config();
  for (int i = 0; i < inner_->numEnvs(); ++i) {
    if (!mask[i]) continue;
    const vision::Frame& f = frames_(i);
    if (f.view.width != c.width || f.view.height != c.height) {
      throw std::runtime_error("camera frames of " + sizeOf(f.view.width, f.view.height) +
                               "; the autoencoder was trained on " + sizeOf(c.width, c.height));
    }
    what_.encoder->setInput(static_cast<int>(encoded_.size()), f.rgb.data());
    encoded_.push_back(i);
  }
  if (encoded_.empty()) return;
  const int n = static_cast<int>(encoded_.size());
  what_.encoder->encode(n);
  const auto z = what_.encoder->latent(n);
  for (int b = 0; b < n; ++b) latent_.col(encoded_[b]) = z.col(b);
}

void CameraObservationEnv::reset(std::span<const std::uint8_t> mask,
                                 std::span<const std::optional<std::uint64_t>> seeds,
                                 rl::GoalObservationBatch& out) {
  inner_->reset(mask, seeds, inner_obs_);
  if (what_.encoder) encode(mask);
  const std::size_t bytes = static_cast<std::size_t>(spec_.pixel_bytes);
  for (int i = 0; i < inner_->numEnvs(); ++i) {
    if (!mask[i]) continue;
    write(i, inner_obs_.observation, out.observation);
    copyGoals(i, inner_obs_, out);
    if (bytes == 0) continue;
    std::uint8_t* mine = pixels_.data() + i * bytes;
    downsample(frames_(i), mine);
    std::copy_n(mine, bytes, out.pixels.data() + i * bytes);
  }
}

void CameraObservationEnv::step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) {
  inner_->step(actions, inner_step_);
  // No frame after a step: the episode's latent and pixels stay what its first frame showed
  // (out.obs.pixels keeps them).
  for (int i = 0; i < inner_->numEnvs(); ++i) {
    write(i, inner_step_.obs.observation, out.obs.observation);
    copyGoals(i, inner_step_.obs, out.obs);
  }
  std::copy(pixels_.begin(), pixels_.end(), out.obs.pixels.begin());
  out.copyOutcomeFrom(inner_step_);
}

}  // namespace reach::agent
