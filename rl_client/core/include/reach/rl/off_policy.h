#pragma once
// The shared off-policy skeleton (after Stable-Baselines3's OffPolicyAlgorithm): experience
// collection from a vectorised goal env, staging of running episodes, replay with HER,
// observation normalisation, training rounds, evaluation and checkpoints. Algorithms (TD3,
// DDPG, SAC) supply the policy and one gradient update on a sampled batch.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "reach/common/rng.h"
#include "reach/nn/keypoint_encoder.h"
#include "reach/nn/mlp.h"
#include "reach/rl/env.h"
#include "reach/rl/her.h"
#include "reach/rl/local_refiner.h"
#include "reach/rl/normalizer.h"
#include "reach/rl/replay_buffer.h"
#include "reach/rl/reward.h"

namespace reach::rl {

class AsyncStepper;
class CriticEnsemble;
class ForkJoin;

struct OffPolicyConfig {
  // Dimensions; TrainerFactory-style callers copy them from EnvSpec.
  int obs_dim = 0, goal_dim = 0, action_dim = 0;
  // Whether the actor and the critics see the desired goal beside the observation. An agent
  // whose observation carries what it knows of the target (an image's latent) has an actor
  // without it; its critics may see it in training (asymmetric actor-critic: the actor alone
  // acts, so evaluation needs no goal) or not (symmetric; HER then has nothing to relabel and
  // is refused). An actor without the goal learns only from samples whose goal HER did not
  // relabel: its observation belongs to the episode's own goal. Refinement, which aims at the
  // desired goal, needs an actor that sees it.
  bool actor_goal_input = true;
  bool critic_goal_input = true;
  // Bytes of the camera frame that comes with each observation (EnvSpec.pixel_bytes); kept in
  // the replay for an actor that reads it. SAC's actor then sees [observation; the keypoints
  // of the frame] through this encoder (nn/keypoint_encoder.h), trained end to end by the
  // actor's loss; one-step episodes only (no frame of the next state is kept), no averaged
  // actor (it would lag the live encoder).
  int pixel_bytes = 0;
  nn::KeypointEncoderConfig pixel_encoder;
  std::vector<int> hidden = {256, 256};
  int batch_size = 256;
  int buffer_size = 1'000'000;
  double gamma = 0.98;
  double tau = 0.005;  // Polyak factor for target networks
  double actor_lr = 1e-3, critic_lr = 1e-3;
  std::int64_t learning_starts = 100;  // env steps of uniform random actions before training
  int train_freq = 1;                  // vector steps between training rounds
  int gradient_steps = 1;              // updates per round
  // Train while the env steps (one thread more); the round then sees the replay without the
  // step in flight. Off: train after each step, on the replay including it.
  bool overlap_collection = false;
  bool normalize = true;
  double obs_clip = 5.0;
  int max_act_batch = 256;  // columns per policy evaluation when acting
  HerConfig her;
  RewardFunction reward;
  std::uint64_t seed = 0;

  // Cloning of replayed actions (hindsight_bc.h; SAC only, TD3/DDPG reject it); 0: off. The filter
  // keeps samples whose action the critics rate above the policy's (Q filter), or every successful
  // one.
  double bc_weight = 0.0;
  bool bc_success_filter = false;
  // > 0: deterministic actions (evaluation) come from a Polyak average of the actor's
  // parameters, updated with this factor after every actor step (rl/policy_average.h).
  double policy_average = 0.0;
  // Refinement of deterministic actions on a local model of the replay's outcomes
  // (local_refiner.h, refineActions()).
  RefineConfig refine;

  // TD3 / DDPG
  double exploration_noise = 0.1;  // Gaussian std in normalised action units
  double policy_noise = 0.2, noise_clip = 0.5;
  int policy_delay = 2;
  bool twin_critics = true;
  double random_action_fraction = 0.0;  // epsilon-random actions (DDPG: 0.1), any algorithm

  // SAC: fixed_alpha set -> fixed entropy coefficient; otherwise tuned toward target_entropy
  // (default -action_dim).
  std::optional<double> fixed_alpha;
  double initial_alpha = 1.0;
  double alpha_lr = 3e-4;
  std::optional<double> target_entropy;
};

struct EpisodeSummary {
  int env_index = 0;
  int length = 0;
  double final_distance = 0.0;
  bool success = false;
  double episode_return = 0.0;
};

struct EvaluationResult {
  int episodes = 0;
  double success_rate = 0.0;
  double mean_distance = 0.0;
};

class OffPolicyAgent;

// Hooks into learn(); the app's curriculum and logging live here.
class TrainingCallback {
 public:
  virtual ~TrainingCallback() = default;
  virtual void onEpisodeEnd(OffPolicyAgent& /*agent*/, const EpisodeSummary& /*episode*/) {}
  // After each vector step (and training round); return false to stop.
  virtual bool onStep(OffPolicyAgent& /*agent*/) { return true; }
};

class OffPolicyAgent {
 public:
  OffPolicyAgent(std::string name, const OffPolicyConfig& config);
  virtual ~OffPolicyAgent();  // out of line: ForkJoin is incomplete here
  OffPolicyAgent(const OffPolicyAgent&) = delete;
  OffPolicyAgent& operator=(const OffPolicyAgent&) = delete;

  // Collects total_env_steps more environment steps (counted over all envs), training as
  // configured. Every reset is seeded from the agent's RNG, so a run is reproducible.
  // continue_episodes: env is the one the previous call collected on and nothing has touched
  // it since; its episodes in flight go on where that call stopped instead of being reset, so
  // a run cut into calls (at checkpoints) is the run made in one. After load() the first call
  // starts the episodes that were in flight at the save again, from their seeds: a resumed
  // run of one-step episodes is the uninterrupted one (longer episodes restart from their
  // first step).
  void learn(VecGoalEnv& env, std::int64_t total_env_steps, TrainingCallback* callback = nullptr,
             bool continue_episodes = false);
  // Actions (action_dim x N) for observations of N envs; exploration unless deterministic.
  void act(const GoalObservationBatch& obs, bool deterministic, MatR& actions);
  // Deterministic actions refined on the replay's local model (config.refine; no-op when off).
  // For deployment and the final evaluation only: the curriculum's evaluations judge the
  // policy itself (refined, they lowered the threshold before the policy was ready: default
  // experiment seed 2, avg d 0.0124 m against 0.0091 m refined at the end only).
  void refineActions(const GoalObservationBatch& obs, MatR& actions);
  // Whether refineActions() changes anything (configured, and a replay to refine on: a
  // checkpoint saved without its replay has none).
  bool refinesActions() const { return refiner_.active(replay_); }
  // `updates` gradient updates on batches from the replay buffer. stepper: the env step in
  // flight meanwhile, if any; the critics' worker waits while it runs.
  void train(int updates, AsyncStepper* stepper = nullptr);
  // A second thread for the twin critics' passes (CriticEnsemble::setWorker) and for the
  // refinements, used whenever the simulator is idle: the same run, bit for bit. Off by
  // default.
  void setSecondThread(bool on);
  // Noise-free episodes on env (use a separate env from training for multi-step episodes).
  EvaluationResult evaluate(VecGoalEnv& env, int episodes);

  // Actor and critic learning rates become scale times the configured ones (a schedule).
  void setLearningRateScale(double scale) {
    setLearningRates(config_.actor_lr * scale, config_.critic_lr * scale);
  }

  void storeEpisode(const EpisodeBuffer& episode);
  void setRewardFunction(const RewardFunction& reward) { sampler_.reward() = reward; }
  const RewardFunction& rewardFunction() const { return sampler_.reward(); }

  // Nets, optimisers, normalisers, RNG, counters and the reward threshold; the replay buffer
  // optionally (it is large and usually not needed to resume a curriculum).
  void save(const std::string& path, bool include_replay = false) const;
  void load(const std::string& path);

  const std::string& name() const { return name_; }
  const OffPolicyConfig& config() const { return config_; }
  std::int64_t envSteps() const { return env_steps_; }
  std::int64_t updates() const { return updates_; }
  const ReplayBuffer& replay() const { return replay_; }
  ReplayBuffer& replay() { return replay_; }
  Rng& rng() { return rng_; }
  // All trainable and target parameters, flattened (tests compare runs with it).
  Vec<double> parameterVector() const;

 protected:
  // One gradient update on the batch; actorState / criticState hold its normalised states.
  virtual void update(const Batch& batch) = 0;
  // Writes n policy actions for the n columns of input (normalised [obs; goal]).
  virtual void policy(const ConstMatRef<Real>& input, bool deterministic, MatRef<Real> out) = 0;
  virtual void setLearningRates(double actor_lr, double critic_lr) = 0;
  virtual void saveModel(nn::BinaryWriter& w) const = 0;
  virtual void loadModel(nn::BinaryReader& r) = 0;
  virtual std::vector<const nn::Mlp<Real>*> networks() const = 0;
  virtual CriticEnsemble& critics() = 0;

  int inputDim() const {
    return config_.obs_dim + (config_.actor_goal_input ? config_.goal_dim : 0);
  }
  // The goal rows of the critics' state (and of state_).
  int stateGoalRows() const { return config_.critic_goal_input ? config_.goal_dim : 0; }
  // The critics' state: [obs; goal], plus toleranceFeature(tau) with tolerance relabelling.
  int criticStateDim() const {
    return config_.obs_dim + stateGoalRows() + (config_.her.relabelsTolerance() ? 1 : 0);
  }
  // The batch's normalised states as the actor and as the critics see them.
  ConstMatRef<Real> actorState(int b) const { return state_.topRows(inputDim()).leftCols(b); }
  ConstMatRef<Real> criticState(int b) const { return state_.leftCols(b); }
  // The same for the n states gathered by gatherNonTerminal.
  ConstMatRef<Real> actorNextState(int n) const {
    return next_state_nt_.topRows(inputDim()).leftCols(n);
  }
  ConstMatRef<Real> criticNextState(int n) const { return next_state_nt_.leftCols(n); }
  // The samples of the batch an actor update learns from (actorSamples() of them) and their
  // states: the whole batch, or its samples with their own goal for an actor without it.
  int actorSamples(const Batch& batch);
  ConstMatRef<Real> actorUpdateState(int n) const {
    return actor_batch_ ? actor_state_.topRows(inputDim()).leftCols(n) : actorState(n);
  }
  ConstMatRef<Real> criticUpdateState(int n) const {
    return actor_batch_ ? actor_state_.leftCols(n) : criticState(n);
  }
  // With probability random_action_fraction, overwrites action with a uniform one (keeps
  // every branch of the action space in the replay); says whether it did.
  bool maybeRandomAction(MatRef<Real> action);
  // Columns of state_ / next_state_ whose transition is not terminal, gathered into
  // next_state_nt_; returns their count (targets are evaluated only for these).
  int gatherNonTerminal(const Batch& batch);
  // Replaces a share of the exploration actions by refined deterministic ones plus a little
  // noise (RefineConfig::explore_fraction).
  void exploreRefined(const GoalObservationBatch& obs, MatR& actions);

  OffPolicyConfig config_;
  Rng rng_;
  MatR state_, next_state_nt_;  // criticStateDim() rows
  // The frames of the columns policy() is given (act(); nullptr without frames).
  const std::uint8_t* act_pixels_ = nullptr;
  std::vector<int> actor_columns_;  // the batch columns actorSamples() kept
  MatR actor_state_;                // actorSamples()' gathered states, when gathered
  bool actor_batch_ = false;        // whether the last actorSamples() gathered
  std::vector<int> nonterminal_;
  std::int64_t updates_ = 0;

 private:
  // out = normalised [obs; goal], the goal rows only when with_goal.
  void normalizeInto(const ConstMatRef<Real>& obs, const ConstMatRef<Real>& goal, bool with_goal,
                     MatRef<Real> out) const;
  void randomActions(MatRef<Real> out);

  std::string name_;
  ReplayBuffer replay_;
  HerSampler sampler_;
  Normalizer obs_norm_, goal_norm_;
  Batch batch_;
  MatR act_input_, nt_obs_, nt_goal_;
  // Refines the given columns of actions toward desired's, shared with the second thread.
  void refineColumns(const ConstMatRef<Real>& desired, MatRef<Real> actions,
                     const std::vector<int>& columns);

  LocalRefiner refiner_, second_refiner_;  // the second: the second thread's scratch
  MatR refined_;                           // exploreRefined's deterministic actions
  Eigen::MatrixXd explore_noise_;          // and the normal draws for their noise
  std::vector<int> refine_columns_;
  std::unique_ptr<ForkJoin> fork_;
  Rng eval_rng_;
  std::int64_t env_steps_ = 0;
  // Collection across learn() calls (continue_episodes): the episodes in flight where the last
  // call stopped (observations, the steps so far), the seed each started from and the seed of
  // the episode after it (drawn when it starts, so an env can start it within the step).
  struct InFlight {
    GoalObservationBatch obs;
    std::vector<EpisodeBuffer> episodes;
    std::vector<double> returns;
    std::vector<std::uint64_t> current, next;
  };
  std::optional<InFlight> in_flight_;
  // From a loaded file: current then next seeds, for the first learn() call (a resume: the
  // episodes in flight at the checkpoint start again from their seeds).
  std::vector<std::uint64_t> saved_seeds_;
  std::int64_t vec_steps_ = 0;  // the phase of train_freq
};

}  // namespace reach::rl
