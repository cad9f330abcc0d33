#include "reach/agent/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <stdexcept>

#include "reach/common/rng.h"

namespace reach::agent {
namespace {

std::string centimetres(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%gcm", std::round(metres * 1000.0) / 10.0);
  return buf;
}

std::string fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

}  // namespace

std::uint64_t evaluationEpisodeSeed(std::uint64_t eval_seed, int episode) {
  return Rng::derived(eval_seed, static_cast<std::uint64_t>(episode)).next();
}

TargetXyz xyzOf(const rl::MatR& goals, int col) {
  TargetXyz t{};
  const int dims = std::min<int>(static_cast<int>(goals.rows()), 3);
  for (int k = 0; k < dims; ++k) t[k] = static_cast<double>(goals(k, col));
  return t;
}

std::vector<EpisodeOutcome> runEvaluation(rl::OffPolicyAgent& agent, rl::VecGoalEnv& env,
                                          int episodes, std::uint64_t eval_seed,
                                          const TargetViews* views) {
  const rl::EnvSpec spec = env.spec();
  const int n = env.numEnvs();
  env.setRewardFunction(agent.rewardFunction());
  rl::GoalObservationBatch obs;
  obs.resize(spec, n);
  rl::StepBatch step;
  step.resize(spec, n);
  rl::MatR actions(spec.action_dim, n);
  std::vector<std::uint8_t> all(n, 1), open(n, 0);
  std::vector<std::optional<std::uint64_t>> seeds(n);
  std::vector<EpisodeOutcome> out(static_cast<std::size_t>(std::max(episodes, 0)));
  for (int first = 0; first < episodes; first += n) {
    const int wave = std::min(n, episodes - first);
    // Envs beyond the wave step along on targets of their own and are ignored.
    for (int i = 0; i < n; ++i) {
      seeds[i] =
          i < wave ? std::optional(evaluationEpisodeSeed(eval_seed, first + i)) : std::nullopt;
    }
    env.reset(all, seeds, obs);
    for (int i = 0; i < wave; ++i) {
      EpisodeOutcome& o = out[first + i];
      o.target = xyzOf(obs.desired_goal, i);
      if (views) {
        o.estimate = o.target;
        o.target = views->truth(i);
        o.extraction = views->verdict(i);
      }
    }
    std::fill(open.begin(), open.end(), 0);
    std::fill(open.begin(), open.begin() + wave, 1);
    int remaining = wave;
    for (int t = 1; remaining > 0; ++t) {
      agent.act(obs, true, actions);
      agent.refineActions(obs, actions);
      env.step(actions, step);
      for (int i = 0; i < wave; ++i) {
        if (!open[i] || !(step.terminated[i] || step.truncated[i])) continue;
        open[i] = 0;
        --remaining;
        EpisodeOutcome& o = out[first + i];
        o.distance = step.distance(i);
        o.steps = t;
        o.achieved = xyzOf(step.obs.achieved_goal, i);
        o.action.assign(actions.col(i).data(), actions.col(i).data() + actions.rows());
        o.touched = step.touched[i] != 0;
      }
      if (t > 10000) throw std::runtime_error("evaluation: episodes do not end");
      obs.observation = step.obs.observation;
      obs.achieved_goal = step.obs.achieved_goal;
      obs.desired_goal = step.obs.desired_goal;
      // Finished envs keep stepping from their final state; they are not counted again.
    }
  }
  return out;
}

EvaluationSummary summarize(const std::vector<double>& distances,
                            const std::vector<double>& thresholds) {
  EvaluationSummary s;
  s.episodes = static_cast<int>(distances.size());
  s.thresholds = thresholds;
  s.success.assign(thresholds.size(), 0.0);
  if (distances.empty()) return s;
  const double n = static_cast<double>(distances.size());
  s.mean_distance = std::accumulate(distances.begin(), distances.end(), 0.0) / n;
  double ss = 0.0;
  for (double d : distances) ss += (d - s.mean_distance) * (d - s.mean_distance);
  s.std_distance = std::sqrt(ss / n);
  std::vector<double> sorted = distances;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t m = sorted.size() / 2;
  s.median_distance = sorted.size() % 2 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  s.max_distance = sorted.back();
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    const auto hits = std::count_if(distances.begin(), distances.end(),
                                    [&](double d) { return d < thresholds[k]; });
    s.success[k] = static_cast<double>(hits) / n;
  }
  return s;
}

std::string jointsLabel(const std::string& action_space) {
  if (action_space == "A1" || action_space == "a1") return "1-3";
  if (action_space == "A2" || action_space == "a2") return "1-3,5";
  if (action_space == "A3" || action_space == "a3") return "1-6";
  return action_space;
}

std::string markdownTable(const RunLabels& labels, const EvaluationSummary& s) {
  // append() chains rather than operator+: GCC 12 warns falsely (-Wrestrict) on the latter.
  std::string header = "| algo | joints | reward | HER | avg d |";
  std::string rule = "|------|--------|--------|-----|-------|";
  std::string row;
  row.append("| ").append(labels.algorithm).append(" | ").append(labels.joints);
  row.append(" | ").append(labels.reward).append(" | ").append(labels.her ? "yes" : "no");
  row.append(" | ").append(fixed(s.mean_distance, 3)).append(" |");
  for (std::size_t k = 0; k < s.thresholds.size(); ++k) {
    const std::string name = centimetres(s.thresholds[k]);
    header.append(" ").append(name).append(" |");
    rule.append(name.size() + 2, '-').append("|");
    row.append(" ").append(fixed(s.success[k], 3)).append(" |");
  }
  header.append(" episodes |");
  rule.append("----------|");
  row.append(" ").append(std::to_string(labels.episodes)).append(" |");
  return header.append("\n").append(rule).append("\n").append(row).append("\n");
}

int touchedCount(const std::vector<EpisodeOutcome>& outcomes) {
  return static_cast<int>(std::count_if(outcomes.begin(), outcomes.end(),
                                        [](const EpisodeOutcome& o) { return o.touched; }));
}

std::string evaluationJson(const RunLabels& labels, const EvaluationSummary& s,
                           std::uint64_t eval_seed, const std::vector<EpisodeOutcome>& outcomes,
                           std::optional<double> training_wall_time_s) {
  nlohmann::json j;
  j["algorithm"] = labels.algorithm;
  j["joints"] = labels.joints;
  j["reward"] = labels.reward;
  j["her"] = labels.her;
  j["training_episodes"] = labels.episodes;
  j["final_threshold"] = labels.final_threshold;
  j["refine_iterations"] = labels.refine_iterations;
  if (training_wall_time_s) j["training_wall_time_s"] = *training_wall_time_s;
  j["evaluation_seed"] = eval_seed;
  j["episodes"] = s.episodes;
  j["mean_distance"] = s.mean_distance;
  j["std_distance"] = s.std_distance;
  j["median_distance"] = s.median_distance;
  j["max_distance"] = s.max_distance;
  j["touched_table"] = touchedCount(outcomes);
  nlohmann::json rates = nlohmann::json::array();
  for (std::size_t k = 0; k < s.thresholds.size(); ++k) {
    rates.push_back({{"threshold", s.thresholds[k]}, {"success_rate", s.success[k]}});
  }
  j["success"] = rates;
  nlohmann::json eps = nlohmann::json::array();
  for (const auto& o : outcomes) {
    nlohmann::json e = {{"target", o.target}, {"achieved", o.achieved},
                        {"action", o.action}, {"distance", o.distance},
                        {"steps", o.steps},   {"touched_table", o.touched}};
    if (o.estimate) {
      e["estimated_target"] = *o.estimate;
      e["extraction"] = o.extraction;
    }
    eps.push_back(std::move(e));
  }
  j["outcomes"] = eps;
  return j.dump(2) + "\n";
}

}  // namespace reach::agent
