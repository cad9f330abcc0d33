#include "reach/rl/her.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace reach::rl {

std::optional<HerStrategy> parseHerStrategy(std::string_view name) {
  if (name == "none") return HerStrategy::kNone;
  if (name == "future") return HerStrategy::kFuture;
  if (name == "final") return HerStrategy::kFinal;
  if (name == "episode") return HerStrategy::kEpisode;
  if (name == "neighbour") return HerStrategy::kNeighbour;
  return std::nullopt;
}

Batch::Batch(TransitionDims d, int max_batch)
    : obs(MatR::Zero(d.obs, max_batch)),
      next_obs(MatR::Zero(d.obs, max_batch)),
      goal(MatR::Zero(d.goal, max_batch)),
      action(MatR::Zero(d.action, max_batch)),
      next_achieved(MatR::Zero(d.goal, max_batch)),
      reward(VecR::Zero(max_batch)),
      terminated(VecR::Zero(max_batch)),
      relabelled(VecR::Zero(max_batch)),
      tolerance(VecR::Zero(max_batch)),
      slot(max_batch, 0) {}

// Slot whose next achieved goal becomes the new desired goal of slot i.
int HerSampler::relabelSource(const ReplayBuffer& buffer, int i, Rng& rng) const {
  const int start = buffer.episodeStart(i), len = buffer.episodeLength(i);
  const int t = (i - start + buffer.capacity()) % buffer.capacity();
  switch (config_.strategy) {
    case HerStrategy::kFuture:
      return buffer.slot(start, t + static_cast<int>(rng.below(len - t)));
    case HerStrategy::kFinal:
      return buffer.slot(start, len - 1);
    case HerStrategy::kEpisode:
      return buffer.slot(start, static_cast<int>(rng.below(len)));
    case HerStrategy::kNone:
    case HerStrategy::kNeighbour:
      break;
  }
  return i;
}

int HerSampler::nearestGoal(const ReplayBuffer& buffer, int i, Rng& rng) const {
  const auto outcome = buffer.next_achieved.col(i);
  int best = i;
  Real best_d2 = std::numeric_limits<Real>::infinity();
  for (int c = 0; c < config_.neighbour_candidates; ++c) {
    const int j = buffer.sampleIndex(rng);
    const Real d2 = (buffer.desired.col(j) - outcome).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = j;
    }
  }
  return best;
}

// Log-uniform: as many relabelled thresholds per doubling of tau.
void HerSampler::drawTolerances(int n, Rng& rng, Batch& out) const {
  const double log_scale = std::log(config_.tolerance_scale);
  for (int j = 0; j < n; ++j) {
    const bool relabel = rng.uniform() < config_.tolerance_fraction;
    const double s = relabel ? std::exp(rng.uniform(0.0, log_scale)) : 1.0;
    out.tolerance(j) = static_cast<Real>(reward_.threshold * s);
  }
}

void HerSampler::sample(const ReplayBuffer& buffer, int n, Rng& rng, Batch& out) const {
  if (buffer.validCount() == 0) throw std::logic_error("sampling from an empty replay buffer");
  if (n > out.obs.cols()) throw std::out_of_range("batch larger than its buffers");
  const bool her = config_.strategy != HerStrategy::kNone && config_.k > 0;
  const double her_ratio = her ? config_.k / (config_.k + 1.0) : 0.0;
  const int g = buffer.dims().goal;
  const int goff = config_.goal_offset_in_obs;
  const bool tolerance = config_.relabelsTolerance();
  for (int j = 0; j < n; ++j) {
    const int i = buffer.sampleIndex(rng);
    out.slot[j] = i;
    out.obs.col(j) = buffer.obs.col(i);
    out.next_obs.col(j) = buffer.next_obs.col(i);
    out.action.col(j) = buffer.action.col(i);
    out.next_achieved.col(j) = buffer.next_achieved.col(i);
    out.reward(j) = buffer.reward(i);
    out.terminated(j) = buffer.terminated(i);
    if (tolerance && config_.terminate_on_success) {
      // Success is decided below, with the sample's own threshold.
      out.terminated(j) = (buffer.terminated(i) > 0 && buffer.success(i) == 0) ? 1 : 0;
    }
    const bool relabel = her && rng.uniform() < her_ratio;
    out.relabelled(j) = relabel ? 1 : 0;
    if (!relabel) {
      out.goal.col(j) = buffer.desired.col(i);
      continue;
    }
    if (config_.strategy == HerStrategy::kNeighbour) {
      const int src = nearestGoal(buffer, i, rng);
      out.slot[j] = src;
      out.obs.col(j) = buffer.obs.col(src);
      out.goal.col(j) = buffer.desired.col(src);
      continue;
    }
    out.goal.col(j) = buffer.next_achieved.col(relabelSource(buffer, i, rng));
    if (goff >= 0) {
      out.obs.col(j).segment(goff, g) = out.goal.col(j);
      out.next_obs.col(j).segment(goff, g) = out.goal.col(j);
    }
    if (config_.terminate_on_success && !tolerance) {
      // Keep terminations that had another cause; success now depends on the new goal.
      const bool other = buffer.terminated(i) > 0 && buffer.success(i) == 0;
      const bool hit = (buffer.next_achieved.col(i) - out.goal.col(j)).norm() < reward_.threshold;
      out.terminated(j) = (other || hit) ? 1 : 0;
    }
  }
  out.size = n;
  if (tolerance) {
    drawTolerances(n, rng, out);
    reward_.compute(out.next_achieved.leftCols(n), out.goal.leftCols(n), out.reward.data(), nullptr,
                    out.tolerance.data());
    if (config_.terminate_on_success) {
      // Every reward type is positive exactly on success (d < the sample's threshold).
      for (int j = 0; j < n; ++j) {
        if (out.reward(j) > 0) out.terminated(j) = 1;
      }
    }
    return;
  }
  if (her || config_.recompute_all_rewards) {
    if (config_.recompute_all_rewards) {
      reward_.compute(out.next_achieved.leftCols(n), out.goal.leftCols(n), out.reward.data());
    } else {
      for (int j = 0; j < n; ++j) {
        if (out.relabelled(j) > 0) {
          out.reward(j) =
              static_cast<Real>(reward_((out.next_achieved.col(j) - out.goal.col(j)).norm()));
        }
      }
    }
  }
}

}  // namespace reach::rl
