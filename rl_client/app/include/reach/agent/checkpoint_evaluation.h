#pragma once
// `reach-agent eval`: the final evaluation of a trained agent and its report files
// (eval.json, eval.md, eval_targets.png and, when the run's metrics CSV is there,
// learning_curves.png), all written atomically.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "reach/agent/env_provider.h"
#include "reach/agent/evaluation.h"
#include "reach/agent/experiment_config.h"
#include "reach/rl/off_policy.h"

namespace reach::agent {

struct EvalOptions {
  std::string out_dir;                         // where the report files go
  std::optional<int> episodes;                 // default: the config's evaluation.episodes
  std::optional<std::uint64_t> seed;           // default: the config's evaluation.seed
  std::string metrics_csv;                     // learning curves from it, if it exists
  std::optional<double> training_wall_time_s;  // recorded in eval.json when known
  // Overrides the config's refine_iterations (rl/local_refiner.h); 0: the policy alone.
  std::optional<int> refine_iterations;
  // key.path=value overrides of the checkpoint's config, as train --set (after
  // refine_iterations), e.g. hyperparameters.refine_restart=true.
  std::vector<std::string> sets;
  // Where the agent's target comes from: "truth" (the simulator), or the top-view camera
  // through "classical" extraction or a trained "cnn" (cnn_model: its file).
  std::string target_from = "truth";
  std::string cnn_model;
  // A latent agent's autoencoder model (evaluateCheckpoint finds the run's).
  std::string latent_model;
};

struct EvalReport {
  EvaluationSummary summary;
  std::optional<ImageTargetStats> image;  // when the target came from the camera
  int refine_iterations = 0;  // the actions were refined on the replay (rl/local_refiner.h)
  int touched = 0;            // episodes whose last step ended touching the table
  std::string markdown;
  std::string json_path, markdown_path, targets_picture, curves_picture;  // curves may be empty
};

EvalReport evaluateAgent(rl::OffPolicyAgent& agent, const ExperimentConfig& config,
                         const std::string& agent_space, std::int64_t training_episodes,
                         EnvProvider& envs, const EvalOptions& options);

// A trained agent rebuilt from a checkpoint, with what it needs to act again.
struct CheckpointAgent {
  ExperimentConfig config;  // as trained (with any refine_iterations override)
  std::string space;        // the action space it acts in
  std::int64_t episodes = 0;
  std::string run_dir;
  std::string latent_model;  // a latent agent's autoencoder
  std::unique_ptr<rl::OffPolicyAgent> agent;
  // One env on which the agent acts as it was trained to.
  EnvRequest envRequest() const;
};

// From a checkpoint directory (as CheckpointDir::locate accepts); refine_iterations overrides
// the config's (0: the policy alone); latent_model empty: the run's own; sets: further
// key.path=value overrides.
CheckpointAgent loadCheckpointAgent(const std::string& dir, EnvProvider& envs,
                                    std::optional<int> refine_iterations = std::nullopt,
                                    std::string latent_model = {},
                                    const std::vector<std::string>& sets = {});

// Rebuilds the agent from a checkpoint directory (as CheckpointDir::locate accepts) and
// evaluates it; out_dir defaults to the run directory's eval/.
EvalReport evaluateCheckpoint(const std::string& dir, EnvProvider& envs, EvalOptions options);

// "SAC", "TD3", "DDPG": as the paper's table names it.
std::string algorithmLabel(const ExperimentConfig& config);

RunLabels labelsFor(const ExperimentConfig& config, const std::string& agent_space,
                    std::int64_t training_episodes, double final_threshold);

}  // namespace reach::agent
