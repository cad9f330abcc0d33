#include "reach/agent/image_target_env.h"

#include <chrono>
#include <stdexcept>

namespace reach::agent {

ImageTargetEnv::ImageTargetEnv(std::unique_ptr<rl::VecGoalEnv> inner, FrameOf frames,
                               std::unique_ptr<vision::TargetExtractor> extractor, int goal_offset,
                               Eigen::Vector3d fallback, FrameOf backgrounds)
    : VecEnvWrapper(std::move(inner)),
      frames_(std::move(frames)),
      backgrounds_(std::move(backgrounds)),
      extractor_(std::move(extractor)),
      goal_offset_(goal_offset),
      fallback_(fallback) {
  if (!inner_ || !frames_ || !extractor_) {
    throw std::invalid_argument("ImageTargetEnv needs an env, its frames and an extractor");
  }
  const auto n = static_cast<std::size_t>(inner_->numEnvs());
  truth_.assign(n, Eigen::Vector3d::Zero());
  estimate_.assign(n, fallback_);
  status_.assign(n, vision::ExtractionStatus::kNoTarget);
}

void ImageTargetEnv::overwrite(int i, rl::GoalObservationBatch& obs) const {
  for (int k = 0; k < 3; ++k) {
    const auto v = static_cast<rl::Real>(estimate_[i][k]);
    obs.desired_goal(k, i) = v;
    obs.observation(goal_offset_ + k, i) = v;
  }
}

void ImageTargetEnv::reset(std::span<const std::uint8_t> mask,
                           std::span<const std::optional<std::uint64_t>> seeds,
                           rl::GoalObservationBatch& out) {
  inner_->reset(mask, seeds, out);
  for (int i = 0; i < inner_->numEnvs(); ++i) {
    if (!mask[i]) continue;
    for (int k = 0; k < 3; ++k) truth_[i][k] = out.desired_goal(k, i);
    const auto t0 = std::chrono::steady_clock::now();
    if (backgrounds_) extractor_->setEpisodeBackground(backgrounds_(i));
    const vision::Extraction e = extractor_->extract(frames_(i));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    status_[i] = e.status;
    // A declined frame: the position of what was seen, if anything, else the table's centre.
    estimate_[i] = e.found() || e.pixels > 0 ? e.position : fallback_;
    // An episode without a seed is one the caller ignores (a batch's unused lanes): not counted.
    if (i < static_cast<int>(seeds.size()) && seeds[i]) count(i, e, seconds);
    overwrite(i, out);
  }
}

void ImageTargetEnv::count(int i, const vision::Extraction& e, double seconds) {
  stats_.extract_seconds += seconds;
  ++stats_.episodes;
  ++stats_.by_status[static_cast<int>(e.status)];
  stats_.errors.push_back((estimate_[i] - truth_[i]).norm());
  stats_.found.push_back(e.found() ? 1 : 0);
}

void ImageTargetEnv::step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) {
  inner_->step(actions, out);
  // The agent never sees the simulator's target, not even after a step.
  for (int i = 0; i < inner_->numEnvs(); ++i) overwrite(i, out.obs);
}

}  // namespace reach::agent
