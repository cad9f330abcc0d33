#pragma once
// Hindsight experience replay (Andrychowicz et al. 2017) at sampling time: a fraction
// k / (k + 1) of sampled transitions get their desired goal replaced by a goal achieved later
// in the same episode (future), at its end (final) or anywhere in it (episode); rewards are
// then recomputed for the whole batch with the current threshold. In one-step episodes every
// strategy picks the step's own achieved goal.
#include <optional>
#include <string_view>

#include "reach/common/rng.h"
#include "reach/rl/replay_buffer.h"
#include "reach/rl/reward.h"

namespace reach::rl {

enum class HerStrategy { kNone, kFuture, kFinal, kEpisode };
std::optional<HerStrategy> parseHerStrategy(std::string_view name);

struct HerConfig {
  HerStrategy strategy = HerStrategy::kFuture;
  int k = 4;
  // Recompute rewards of non-relabelled samples too, so a curriculum's new threshold applies
  // to old experience.
  bool recompute_all_rewards = true;
  // Episodes that end on success (the paper's several-tries variant) must have "terminated"
  // recomputed for the relabelled goal.
  bool terminate_on_success = false;
  // Where the observation carries the desired goal (the Reach layout has the target at 3..5);
  // -1 when it does not. Relabelled samples get the new goal written there too.
  int goal_offset_in_obs = -1;
};

struct Batch {
  Batch() = default;
  Batch(TransitionDims dims, int max_batch);
  int size = 0;
  MatR obs, next_obs, goal, action, next_achieved;
  VecR reward, terminated, relabelled;
};

class HerSampler {
 public:
  HerSampler(HerConfig config, RewardFunction reward) : config_(config), reward_(reward) {}

  void sample(const ReplayBuffer& buffer, int batch_size, Rng& rng, Batch& out) const;

  const HerConfig& config() const { return config_; }
  RewardFunction& reward() { return reward_; }
  const RewardFunction& reward() const { return reward_; }

 private:
  int relabelSource(const ReplayBuffer& buffer, int i, Rng& rng) const;
  HerConfig config_;
  RewardFunction reward_;
};

}  // namespace reach::rl
