#include "reach/rl/off_policy.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "reach/nn/archive_file.h"
#include "reach/rl/async_step.h"
#include "reach/rl/critic_ensemble.h"
#include "reach/rl/fork_join.h"

namespace reach::rl {
namespace {

// Version 3: the archive ends in a checksum (a damaged file is refused, not loaded) and keeps
// the collection's state (the vector steps taken, the seeds of the episodes in flight and of
// the next ones). Version 1 files (neither) still load; version 2 was never released.
constexpr nn::ArchiveFormat kAgentFile{"agent file", "reach-rl-checkpoint", 3, 1};
constexpr std::uint64_t kEvalStream = 2;

TransitionDims dimsOf(const OffPolicyConfig& c) {
  return {c.obs_dim, c.goal_dim, c.action_dim, c.pixel_bytes};
}

std::int64_t checkedCount(std::int64_t n, const char* what) {
  if (n < 0) throw std::runtime_error(std::string(what) + " " + std::to_string(n) + " is negative");
  return n;
}

// xoshiro's all-zero state is a fixed point (every draw 0, and normal() would wait forever
// for a positive uniform); the cached normal is a flag and a finite value.
Rng::State checkedRngState(const Rng::State& s, const char* what) {
  const bool zero = s.s[0] == 0 && s.s[1] == 0 && s.s[2] == 0 && s.s[3] == 0;
  if (zero || s.has_cached_normal > 1 || !std::isfinite(s.cached_normal)) {
    throw std::runtime_error(std::string(what) +
                             " random state is not one the generator can reach");
  }
  return s;
}

RewardFunction checkedReward(RewardType type, double threshold) {
  const auto t = static_cast<int>(type);
  if (t < static_cast<int>(RewardType::kSparse) || t > static_cast<int>(RewardType::kExtraDense)) {
    throw std::runtime_error("reward type " + std::to_string(t) + " is unknown");
  }
  if (!(threshold > 0.0 && std::isfinite(threshold))) {
    throw std::runtime_error("reward threshold " + std::to_string(threshold) +
                             " is not a positive distance");
  }
  return {type, threshold};
}

}  // namespace

OffPolicyAgent::OffPolicyAgent(std::string name, const OffPolicyConfig& config)
    : config_(config),
      rng_(config.seed),
      name_(std::move(name)),
      replay_(dimsOf(config), config.buffer_size),
      sampler_(config.her, config.reward),
      obs_norm_(config.obs_dim, config.obs_clip),
      goal_norm_(config.goal_dim, config.obs_clip),
      batch_(dimsOf(config), config.batch_size),
      refiner_(config.action_dim, config.goal_dim, config.refine),
      second_refiner_(config.action_dim, config.goal_dim, config.refine),
      refined_(config.action_dim, config.max_act_batch),
      explore_noise_(config.action_dim, config.max_act_batch),
      eval_rng_(Rng::derived(config.seed, kEvalStream)) {
  if (config.obs_dim < 1 || config.goal_dim < 1 || config.action_dim < 1) {
    throw std::invalid_argument("OffPolicyConfig: obs, goal and action dims must be set");
  }
  if (config.actor_goal_input && !config.critic_goal_input) {
    throw std::invalid_argument(
        "OffPolicyConfig: an actor that sees the goal needs critics that do");
  }
  // Goal relabelling needs critics that see the goal; neighbour relabelling swaps whole
  // observations and needs none.
  const bool her = config.her.strategy != HerStrategy::kNone &&
                   config.her.strategy != HerStrategy::kNeighbour && config.her.k > 0;
  if (!config.actor_goal_input && config.refine.enabled()) {
    throw std::invalid_argument(
        "OffPolicyConfig: refinement aims at the goal the actor does not see");
  }
  if (!config.actor_goal_input && config.bc_weight > 0) {
    throw std::invalid_argument("OffPolicyConfig: cloning needs an actor that sees the goal");
  }
  if (!config.critic_goal_input && her) {
    throw std::invalid_argument("OffPolicyConfig: HER relabels a goal that no network sees");
  }
  state_ = MatR::Zero(criticStateDim(), config.batch_size);
  next_state_nt_ = MatR::Zero(criticStateDim(), config.batch_size);
  nt_obs_ = MatR::Zero(config.obs_dim, config.batch_size);
  nt_goal_ = MatR::Zero(config.goal_dim, config.batch_size);
  act_input_ = MatR::Zero(inputDim(), config.max_act_batch);
  if (!config.actor_goal_input && config.critic_goal_input) {
    actor_state_ = MatR::Zero(criticStateDim(), config.batch_size);
  }
  nonterminal_.reserve(config.batch_size);
  actor_columns_.reserve(config.batch_size);
}

void OffPolicyAgent::normalizeInto(const ConstMatRef<Real>& obs, const ConstMatRef<Real>& goal,
                                   bool with_goal, MatRef<Real> out) const {
  if (config_.normalize) {
    obs_norm_.normalize(obs, out.topRows(config_.obs_dim));
    if (with_goal) goal_norm_.normalize(goal, out.middleRows(config_.obs_dim, config_.goal_dim));
  } else {
    out.topRows(config_.obs_dim) = obs;
    if (with_goal) out.middleRows(config_.obs_dim, config_.goal_dim) = goal;
  }
}

int OffPolicyAgent::actorSamples(const Batch& batch) {
  // Only goal relabelling leaves a sample's observation with another goal.
  actor_batch_ = actor_state_.size() > 0 && config_.her.strategy != HerStrategy::kNone &&
                 config_.her.strategy != HerStrategy::kNeighbour && config_.her.k > 0;
  actor_columns_.clear();
  if (!actor_batch_) {
    for (int j = 0; j < batch.size; ++j) actor_columns_.push_back(j);
    return batch.size;
  }
  for (int j = 0; j < batch.size; ++j) {
    if (batch.relabelled(j) != 0) continue;
    actor_state_.col(static_cast<int>(actor_columns_.size())) = state_.col(j);
    actor_columns_.push_back(j);
  }
  return static_cast<int>(actor_columns_.size());
}

int OffPolicyAgent::gatherNonTerminal(const Batch& batch) {
  nonterminal_.clear();
  for (int j = 0; j < batch.size; ++j) {
    if (batch.terminated(j) == 0) nonterminal_.push_back(j);
  }
  const int n = static_cast<int>(nonterminal_.size());
  for (int k = 0; k < n; ++k) {
    nt_obs_.col(k) = batch.next_obs.col(nonterminal_[k]);
    nt_goal_.col(k) = batch.goal.col(nonterminal_[k]);
  }
  if (n == 0) return 0;
  const int rows = config_.obs_dim + stateGoalRows();
  normalizeInto(nt_obs_.leftCols(n), nt_goal_.leftCols(n), config_.critic_goal_input,
                next_state_nt_.topRows(rows).leftCols(n));
  if (config_.her.relabelsTolerance()) {
    for (int k = 0; k < n; ++k) {
      next_state_nt_(rows, k) = toleranceFeature(batch.tolerance(nonterminal_[k]));
    }
  }
  return n;
}

void OffPolicyAgent::storeEpisode(const EpisodeBuffer& episode) {
  const int len = episode.length();
  if (len == 0) return;
  replay_.addEpisode(episode);
  if (config_.normalize) {
    obs_norm_.update(episode.obs.leftCols(len));
    goal_norm_.update(episode.desired.leftCols(len));
    goal_norm_.update(episode.next_achieved.leftCols(len));
  }
}

OffPolicyAgent::~OffPolicyAgent() = default;

void OffPolicyAgent::setSecondThread(bool on) {
  if (on && !fork_) fork_ = std::make_unique<ForkJoin>();
  critics().setWorker(on ? fork_.get() : nullptr);
  if (!on) fork_.reset();
}

void OffPolicyAgent::train(int updates, AsyncStepper* stepper) {
  if (replay_.validCount() == 0) return;
  const int b = config_.batch_size;
  CriticEnsemble& q = critics();
  for (int u = 0; u < updates; ++u) {
    if (q.parallel()) q.useWorker(!stepper || !stepper->inFlight());
    sampler_.sample(replay_, b, rng_, batch_);
    const int rows = config_.obs_dim + stateGoalRows();
    normalizeInto(batch_.obs.leftCols(b), batch_.goal.leftCols(b), config_.critic_goal_input,
                  state_.topRows(rows).leftCols(b));
    if (config_.her.relabelsTolerance()) {
      state_.row(rows).head(b) = batch_.tolerance.head(b).unaryExpr(&toleranceFeature).transpose();
    }
    update(batch_);
    ++updates_;
  }
}

bool OffPolicyAgent::maybeRandomAction(MatRef<Real> action) {
  if (config_.random_action_fraction <= 0 || rng_.uniform() >= config_.random_action_fraction) {
    return false;
  }
  randomActions(action);
  return true;
}

void OffPolicyAgent::randomActions(MatRef<Real> out) {
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    out.data()[i] = static_cast<Real>(rng_.uniform(-1.0, 1.0));
  }
}

void OffPolicyAgent::act(const GoalObservationBatch& obs, bool deterministic, MatR& actions) {
  const int n = static_cast<int>(obs.observation.cols());
  if (actions.rows() != config_.action_dim || actions.cols() != n) {
    actions.resize(config_.action_dim, n);
  }
  for (int s = 0; s < n; s += config_.max_act_batch) {
    const int c = std::min(config_.max_act_batch, n - s);
    normalizeInto(obs.observation.middleCols(s, c), obs.desired_goal.middleCols(s, c),
                  config_.actor_goal_input, act_input_.leftCols(c));
    act_pixels_ = config_.pixel_bytes > 0
                      ? obs.pixels.data() + static_cast<std::size_t>(s) * config_.pixel_bytes
                      : nullptr;
    policy(act_input_.leftCols(c), deterministic, actions.middleCols(s, c));
  }
}

void OffPolicyAgent::exploreRefined(const GoalObservationBatch& obs, MatR& actions) {
  const RefineConfig& r = config_.refine;
  if (r.explore_fraction <= 0 || !refinesActions()) return;
  act(obs, true, refined_);
  // The draws first, in the order of one pass (which columns, then each one's noise); the
  // refinements draw nothing, so they can then run on both threads.
  refine_columns_.clear();
  for (int j = 0; j < actions.cols(); ++j) {
    if (rng_.uniform() >= r.explore_fraction) continue;
    refine_columns_.push_back(j);
    for (int k = 0; k < actions.rows(); ++k) explore_noise_(k, j) = rng_.normal();
  }
  refineColumns(obs.desired_goal, refined_.leftCols(actions.cols()), refine_columns_);
  for (int j : refine_columns_) {
    for (int k = 0; k < actions.rows(); ++k) {
      const double a = refined_(k, j) + r.explore_noise * explore_noise_(k, j);
      actions(k, j) = static_cast<Real>(std::clamp(a, -1.0, 1.0));
    }
  }
}

void OffPolicyAgent::refineActions(const GoalObservationBatch& obs, MatR& actions) {
  if (!config_.refine.enabled()) return;
  refine_columns_.resize(actions.cols());
  for (int j = 0; j < actions.cols(); ++j) refine_columns_[j] = j;
  refineColumns(obs.desired_goal, actions, refine_columns_);
}

// Each refinement depends on the replay and its own column only, so the lanes' shares give
// what one pass gives.
void OffPolicyAgent::refineColumns(const ConstMatRef<Real>& desired, MatRef<Real> actions,
                                   const std::vector<int>& columns) {
  const std::size_t lanes = fork_ && columns.size() > 1 ? 2 : 1;
  const auto lane = [&](int id) {
    LocalRefiner& refiner = id == 0 ? refiner_ : second_refiner_;
    for (std::size_t c = id; c < columns.size(); c += lanes) {
      refiner.refine(replay_, desired.col(columns[c]), actions.col(columns[c]));
    }
  };
  if (lanes == 2) {
    fork_->run(lane);
  } else {
    lane(0);
  }
}

void OffPolicyAgent::learn(VecGoalEnv& env, std::int64_t total_env_steps,
                           TrainingCallback* callback, bool continue_episodes) {
  const EnvSpec spec = env.spec();
  if (spec.obs_dim != config_.obs_dim || spec.goal_dim != config_.goal_dim ||
      spec.action_dim != config_.action_dim || spec.pixel_bytes != config_.pixel_bytes) {
    throw std::invalid_argument("environment dimensions differ from the agent's");
  }
  const int n = env.numEnvs();
  env.setRewardFunction(sampler_.reward());
  StepBatch step;
  step.resize(spec, n);
  std::vector<std::uint8_t> mask(n, 1);
  std::vector<std::optional<std::uint64_t>> reset_seeds(n);
  const bool continuing =
      continue_episodes && in_flight_ && static_cast<int>(in_flight_->returns.size()) == n;
  if (!continuing) {
    // From a file: the episodes in flight at the checkpoint start again from their seeds.
    const bool resumed = saved_seeds_.size() == 2 * static_cast<std::size_t>(n);
    in_flight_.emplace();
    InFlight& f = *in_flight_;
    f.obs.resize(spec, n);
    f.episodes.assign(n, EpisodeBuffer(dimsOf(config_), spec.max_episode_steps));
    f.returns.assign(n, 0.0);
    f.current.resize(n);
    f.next.resize(n);
    for (int i = 0; i < n; ++i) {
      f.current[i] = resumed ? saved_seeds_[i] : rng_.next();
      f.next[i] = resumed ? saved_seeds_[n + i] : rng_.next();
      reset_seeds[i] = f.current[i];
    }
    saved_seeds_.clear();
    env.reset(mask, reset_seeds, f.obs);
  }
  // The state lives in the agent between calls; the loop works on it in place.
  GoalObservationBatch& obs = in_flight_->obs;
  std::vector<EpisodeBuffer>& episodes = in_flight_->episodes;
  std::vector<double>& returns = in_flight_->returns;
  std::vector<std::uint64_t>& current = in_flight_->current;
  std::vector<std::uint64_t>& next = in_flight_->next;
  MatR actions(config_.action_dim, n);
  // Overlapped, the training round of a vector step runs while the env simulates it, on the
  // replay as it was before the step: same arithmetic whatever the timing, so still seeded.
  std::optional<AsyncStepper> stepper;
  if (config_.overlap_collection) stepper.emplace(env);
  const std::int64_t target = env_steps_ + total_env_steps;
  while (env_steps_ < target) {
    const std::int64_t vec_step = ++vec_steps_;
    if (env_steps_ < config_.learning_starts) {
      randomActions(actions);
    } else {
      act(obs, false, actions);
      exploreRefined(obs, actions);
    }
    const bool train_now =
        env_steps_ + n > config_.learning_starts && vec_step % config_.train_freq == 0;
    env.setNextResetSeeds(next);
    if (stepper) {
      stepper->start(actions, step);
      if (train_now) train(config_.gradient_steps, &*stepper);
      stepper->wait();
    } else {
      env.step(actions, step);
    }
    bool any_done = false;
    for (int i = 0; i < n; ++i) {
      if (step.dropped[i]) {  // lost in flight: nothing of it is stored or reported
        episodes[i].clear();
        returns[i] = 0.0;
        mask[i] = 1;
        any_done = true;
        continue;
      }
      const bool done = step.terminated[i] || step.truncated[i];
      const std::uint8_t* frame = config_.pixel_bytes > 0
                                      ? obs.pixels.data() + std::size_t{1} * i * config_.pixel_bytes
                                      : nullptr;
      episodes[i].append(obs.observation.col(i), obs.achieved_goal.col(i), obs.desired_goal.col(i),
                         actions.col(i), step.reward(i), step.obs.observation.col(i),
                         step.obs.achieved_goal.col(i), step.terminated[i], step.success[i], frame);
      returns[i] += step.reward(i);
      mask[i] = done;
      if (!done) continue;
      any_done = true;
      storeEpisode(episodes[i]);
      const EpisodeSummary summary{i, episodes[i].length(), step.distance(i), step.success[i] != 0,
                                   returns[i]};
      episodes[i].clear();
      returns[i] = 0.0;
      if (callback) callback->onEpisodeEnd(*this, summary);
    }
    obs.observation = step.obs.observation;
    obs.achieved_goal = step.obs.achieved_goal;
    obs.desired_goal = step.obs.desired_goal;
    obs.pixels = step.obs.pixels;
    if (any_done) {
      for (int i = 0; i < n; ++i) reset_seeds[i] = next[i];
      env.reset(mask, reset_seeds, obs);
      for (int i = 0; i < n; ++i) {
        if (!mask[i]) continue;
        current[i] = next[i];
        next[i] = rng_.next();
      }
    }
    env_steps_ += n;
    if (!stepper && train_now) train(config_.gradient_steps);
    if (callback && !callback->onStep(*this)) break;
  }
}

EvaluationResult OffPolicyAgent::evaluate(VecGoalEnv& env, int episodes) {
  const EnvSpec spec = env.spec();
  const int n = env.numEnvs();
  env.setRewardFunction(sampler_.reward());
  GoalObservationBatch obs;
  obs.resize(spec, n);
  StepBatch step;
  step.resize(spec, n);
  MatR actions(config_.action_dim, n);
  std::vector<std::uint8_t> all(n, 1), finished(n, 0), mask(n, 0);
  std::vector<std::optional<std::uint64_t>> seeds(n);
  EvaluationResult result;
  double distance_sum = 0.0, successes = 0.0;
  // Waves of N episodes; each env counts only its first episode per wave, so short
  // (successful) episodes are not over-represented.
  while (result.episodes < episodes) {
    for (auto& s : seeds) s = eval_rng_.next();
    env.reset(all, seeds, obs);
    std::fill(finished.begin(), finished.end(), 0);
    const int wave = std::min(n, episodes - result.episodes);
    int open = n;
    while (open > 0) {
      act(obs, true, actions);
      env.step(actions, step);
      std::fill(mask.begin(), mask.end(), 0);
      for (int i = 0; i < n; ++i) {
        if (!finished[i] && step.dropped[i]) {  // lost in flight: restart it, count nothing
          mask[i] = 1;
          continue;
        }
        if (finished[i] || !(step.terminated[i] || step.truncated[i])) continue;
        finished[i] = 1;
        --open;
        mask[i] = 1;
        if (i < wave) {
          distance_sum += step.distance(i);
          successes += step.success[i] ? 1.0 : 0.0;
        }
      }
      obs.observation = step.obs.observation;
      obs.achieved_goal = step.obs.achieved_goal;
      obs.desired_goal = step.obs.desired_goal;
      obs.pixels = step.obs.pixels;
      // Finished envs are restarted (and ignored) so that every env can be stepped.
      if (open > 0) {
        for (int i = 0; i < n; ++i)
          if (mask[i] && !finished[i]) seeds[i] = eval_rng_.next();
        env.reset(mask, seeds, obs);
      }
    }
    result.episodes += wave;
  }
  result.success_rate = successes / result.episodes;
  result.mean_distance = distance_sum / result.episodes;
  return result;
}

void OffPolicyAgent::save(const std::string& path, bool include_replay) const {
  nn::saveArchiveFile(path, kAgentFile, [&](nn::BinaryWriter& w) {
    w.tag(name_);
    w.pod(config_.obs_dim);
    w.pod(config_.goal_dim);
    w.pod(config_.action_dim);
    w.pod(env_steps_);
    w.pod(updates_);
    w.pod(rng_.state());
    w.pod(eval_rng_.state());
    w.pod(sampler_.reward().type);
    w.pod(sampler_.reward().threshold);
    obs_norm_.save(w);
    goal_norm_.save(w);
    saveModel(w);
    w.pod(vec_steps_);
    // The seeds of the episodes in flight and of the ones after them, for a resume.
    const std::uint32_t envs = in_flight_ ? static_cast<std::uint32_t>(in_flight_->current.size())
                                          : static_cast<std::uint32_t>(saved_seeds_.size() / 2);
    w.pod(envs);
    for (std::uint32_t i = 0; i < envs; ++i) {
      w.pod(in_flight_ ? in_flight_->current[i] : saved_seeds_[i]);
    }
    for (std::uint32_t i = 0; i < envs; ++i) {
      w.pod(in_flight_ ? in_flight_->next[i] : saved_seeds_[envs + i]);
    }
    w.pod(static_cast<std::uint8_t>(include_replay));
    if (include_replay) replay_.save(w);
  });
}

void OffPolicyAgent::load(const std::string& path) {
  nn::loadArchiveFile(path, kAgentFile, [&](nn::BinaryReader& r, std::uint32_t version) {
    r.expectTag(name_);
    if (r.pod<int>() != config_.obs_dim || r.pod<int>() != config_.goal_dim ||
        r.pod<int>() != config_.action_dim) {
      throw std::runtime_error("another agent's dimensions (observation, goal, action)");
    }
    env_steps_ = checkedCount(r.pod<std::int64_t>(), "environment steps");
    updates_ = checkedCount(r.pod<std::int64_t>(), "updates");
    rng_.setState(checkedRngState(r.pod<Rng::State>(), "the agent's"));
    eval_rng_.setState(checkedRngState(r.pod<Rng::State>(), "the evaluation's"));
    const auto reward_type = r.pod<RewardType>();
    sampler_.reward() = checkedReward(reward_type, r.pod<double>());
    obs_norm_.load(r);
    goal_norm_.load(r);
    loadModel(r);
    vec_steps_ = 0;
    in_flight_.reset();
    saved_seeds_.clear();
    if (version >= 3) {
      vec_steps_ = checkedCount(r.pod<std::int64_t>(), "vector steps");
      const auto envs = r.pod<std::uint32_t>();
      if (envs > 1u << 16 || 2 * std::size_t{envs} * sizeof(std::uint64_t) > r.remaining()) {
        throw std::runtime_error("environment count " + std::to_string(envs) +
                                 " out of range (or more seeds than the file holds)");
      }
      saved_seeds_.resize(2 * static_cast<std::size_t>(envs));
      for (auto& seed : saved_seeds_) seed = r.pod<std::uint64_t>();
    }
    if (r.pod<std::uint8_t>()) replay_.load(r);
    if (!r.atEnd()) throw std::runtime_error("trailing bytes after the agent");
  });
}

Vec<double> OffPolicyAgent::parameterVector() const {
  Eigen::Index total = 0;
  const auto nets = networks();
  for (const auto* net : nets) total += net->numParams();
  Vec<double> p(total);
  Eigen::Index off = 0;
  for (const auto* net : nets) {
    for (int l = 0; l < net->numLayers(); ++l) {
      const auto& layer = net->layer(l);
      p.segment(off, layer.W.size()) = layer.W.reshaped().cast<double>();
      off += layer.W.size();
      p.segment(off, layer.b.size()) = layer.b.cast<double>();
      off += layer.b.size();
    }
  }
  return p;
}

}  // namespace reach::rl
