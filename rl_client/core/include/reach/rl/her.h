#pragma once
// Hindsight experience replay (Andrychowicz et al. 2017) at sampling time: a fraction
// k / (k + 1) of sampled transitions get their desired goal replaced by a goal achieved later
// in the same episode (future), at its end (final) or anywhere in it (episode); rewards are
// then recomputed for the whole batch with the current threshold. In one-step episodes every
// strategy picks the step's own achieved goal.
//
// neighbour (one-step episodes that all start from the same state, as Reach's do: the arm at
// its initial pose) relabels the other way round: the sample keeps its action and outcome
// and takes the observation and goal of another stored episode, the one whose goal is
// nearest the outcome among `neighbour_candidates` drawn at random. The same action from the
// same start reaches the same place, so the pair is a real transition with an exact reward,
// and the observation stays the one that goes with the goal: for an agent whose observation
// shows the target (a latent, a frame) instead of telling it, where goal relabelling would
// leave it showing another.
#include <cmath>
#include <optional>
#include <string_view>

#include "reach/common/rng.h"
#include "reach/rl/replay_buffer.h"
#include "reach/rl/reward.h"

namespace reach::rl {

enum class HerStrategy { kNone, kFuture, kFinal, kEpisode, kNeighbour };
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
  // Tolerance relabelling: this share of samples also gets its success threshold replaced,
  // by threshold * s with s log-uniform in [1, tolerance_scale]; rewards are computed with
  // each sample's threshold and the critics see it (Batch::tolerance, toleranceFeature).
  // The threshold is then part of the goal: one critic learns the looser thresholds from the
  // same data, so a target missed by more than the curriculum's current threshold still has
  // a gradient toward it. 0: off (the critics see no threshold).
  double tolerance_fraction = 0.0;
  double tolerance_scale = 8.0;
  int neighbour_candidates = 256;  // kNeighbour: stored episodes drawn per relabelled sample
  bool relabelsTolerance() const { return tolerance_fraction > 0; }
};

// What the critics see of a threshold tau (m): log10(tau / 2 cm), 0 at 2 cm, 1 at 20 cm.
inline Real toleranceFeature(Real tau) { return std::log10(tau / Real(0.02)); }

struct Batch {
  Batch() = default;
  Batch(TransitionDims dims, int max_batch);
  int size = 0;
  MatR obs, next_obs, goal, action, next_achieved;
  VecR reward, terminated, relabelled;
  VecR tolerance;         // each sample's success threshold (m), with tolerance relabelling only
  std::vector<int> slot;  // each sample's replay slot (its frame: ReplayBuffer::pixelsAt)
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
  // kNeighbour: of the candidates drawn, the slot whose desired goal is nearest slot i's
  // outcome.
  int nearestGoal(const ReplayBuffer& buffer, int i, Rng& rng) const;
  void drawTolerances(int n, Rng& rng, Batch& out) const;
  HerConfig config_;
  RewardFunction reward_;
};

}  // namespace reach::rl
