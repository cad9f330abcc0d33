#pragma once
// The final evaluation: N episodes whose targets the server draws from reset seeds derived
// from the evaluation seed (which training never uses), deterministic actions, and the
// numbers of the paper's results table. The spawn rule lives in the server's scene only.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "reach/rl/env.h"
#include "reach/rl/off_policy.h"

namespace reach::agent {

using TargetXyz = std::array<double, 3>;

// The reset seed of evaluation episode `episode` (0-based): the same episode gets the same
// target whatever the number of envs or servers.
std::uint64_t evaluationEpisodeSeed(std::uint64_t eval_seed, int episode);

// The first three goal coordinates of column col (the rest 0).
TargetXyz xyzOf(const rl::MatR& goals, int col);

// Makes env reset its next episodes onto these targets, in env order.
using SetTargets = std::function<void(std::vector<TargetXyz>)>;

// The circle around the robot base where no target spawns (from the server's Spec).
struct ExclusionCircle {
  double x = 0.0, y = 0.0, radius = 0.0;
};

struct EpisodeOutcome {
  TargetXyz target{};
  double distance = 0.0;
  int steps = 0;
  TargetXyz achieved{};        // where the hand ended (the achieved goal)
  std::vector<double> action;  // the last step's normalised action (why a target failed)
  bool touched = false;        // the last step ended touching the table
  // With the target taken from the camera: what the agent was given, and the extractor's
  // verdict on the frame ("found", or why it declined).
  std::optional<TargetXyz> estimate;
  std::string extraction;
};

// Where the episode's target really was and what the agent saw, for environments that do
// not show the agent the simulator's target (ImageTargetEnv).
struct TargetViews {
  std::function<TargetXyz(int env)> truth;
  std::function<std::string(int env)> verdict;
};

// Runs `episodes` episodes in waves of env.numEnvs(), episode k reset with
// evaluationEpisodeSeed(eval_seed, k); returns them in episode order, each with the target
// its reset observation showed (the first goal coordinates; the rest 0). env must honour
// the reset seeds on every reset (a GrpcVecEnv without fold_resets).
std::vector<EpisodeOutcome> runEvaluation(rl::OffPolicyAgent& agent, rl::VecGoalEnv& env,
                                          int episodes, std::uint64_t eval_seed,
                                          const TargetViews* views = nullptr);
// Episodes whose last step ended touching the table.
int touchedCount(const std::vector<EpisodeOutcome>& outcomes);

struct EvaluationSummary {
  int episodes = 0;
  double mean_distance = 0.0, std_distance = 0.0, median_distance = 0.0, max_distance = 0.0;
  std::vector<double> thresholds;
  std::vector<double> success;  // fraction with d < threshold, per threshold
};

EvaluationSummary summarize(const std::vector<double>& distances,
                            const std::vector<double>& thresholds);

// Row labels of the paper's table.
struct RunLabels {
  std::string algorithm;  // "SAC"
  std::string joints;     // "1-6"
  std::string reward;     // "sparse"
  bool her = false;
  std::int64_t episodes = 0;  // training episodes
  double final_threshold = 0.0;
  int refine_iterations = 0;  // deterministic actions refined (rl/local_refiner.h); 0: not
};
std::string jointsLabel(const std::string& action_space);

// | algo | joints | reward | HER | avg d | 20cm | 15cm | ... | episodes |, header and one row.
std::string markdownTable(const RunLabels& labels, const EvaluationSummary& s);
// training_wall_time_s: recorded when known (not when a checkpoint is evaluated later).
std::string evaluationJson(const RunLabels& labels, const EvaluationSummary& s,
                           std::uint64_t eval_seed, const std::vector<EpisodeOutcome>& outcomes,
                           std::optional<double> training_wall_time_s = std::nullopt);

}  // namespace reach::agent
