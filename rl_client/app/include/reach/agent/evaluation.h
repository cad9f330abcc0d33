#pragma once
// The final evaluation: N episodes on fixed targets drawn from the evaluation seed (which
// training never uses), deterministic actions, and the numbers of the paper's results table.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "reach/rl/env.h"
#include "reach/rl/off_policy.h"

namespace reach::agent {

using TargetXyz = std::array<double, 3>;

// The "whole table" spawn rule: x ~ U(-0.44, 0.48), y ~ U(-0.48, 0.44), z = target_z,
// redrawn within 0.2 m of the base at (0.017, 0.4).
std::vector<TargetXyz> drawEvaluationTargets(int n, std::uint64_t seed, double target_z = 1.12);

// Makes env reset its next episodes onto these targets, in env order.
using SetTargets = std::function<void(std::vector<TargetXyz>)>;

struct EpisodeOutcome {
  TargetXyz target{};
  double distance = 0.0;
  int steps = 0;
};

// Runs one episode per target in waves of env.numEnvs(); returns them in target order.
std::vector<EpisodeOutcome> runEvaluation(rl::OffPolicyAgent& agent, rl::VecGoalEnv& env,
                                          const SetTargets& set_targets,
                                          const std::vector<TargetXyz>& targets);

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
};
std::string jointsLabel(const std::string& action_space);

// | algo | joints | reward | HER | avg d | 20cm | 15cm | ... | episodes |, header and one row.
std::string markdownTable(const RunLabels& labels, const EvaluationSummary& s);
std::string evaluationJson(const RunLabels& labels, const EvaluationSummary& s,
                           std::uint64_t eval_seed, const std::vector<EpisodeOutcome>& outcomes);

}  // namespace reach::agent
