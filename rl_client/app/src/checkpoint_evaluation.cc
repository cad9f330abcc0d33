#include "reach/agent/checkpoint_evaluation.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "reach/agent/agent_factory.h"
#include "reach/agent/checkpoint.h"
#include "reach/agent/image_target_env.h"
#include "reach/agent/latent_model.h"
#include "reach/agent/pictures.h"
#include "reach/agent/target_extractors.h"
#include "reach/agent/trainer.h"
#include "reach/agent/training_metrics.h"
#include "reach/common/atomic_file.h"
#include "reach/nn/binary_io.h"

namespace fs = std::filesystem;

namespace reach::agent {

std::string algorithmLabel(const ExperimentConfig& c) {
  std::string a = algorithmName(c.algorithm);
  std::transform(a.begin(), a.end(), a.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  return a;
}

RunLabels labelsFor(const ExperimentConfig& c, const std::string& agent_space,
                    std::int64_t training_episodes, double final_threshold) {
  RunLabels l;
  l.algorithm = algorithmLabel(c);
  l.joints = jointsLabel(agent_space);
  l.reward = c.reward == "extra_dense" ? "extra dense" : c.reward;
  l.her = c.her.strategy != "none" && c.her.k > 0;
  l.episodes = training_episodes;
  l.final_threshold = final_threshold;
  return l;
}

EvalReport evaluateAgent(rl::OffPolicyAgent& agent, const ExperimentConfig& c,
                         const std::string& agent_space, std::int64_t training_episodes,
                         EnvProvider& envs, const EvalOptions& o) {
  const int episodes = o.episodes.value_or(c.evaluation.episodes);
  const std::uint64_t seed = o.seed.value_or(c.evaluation.seed);
  const bool from_image = o.target_from != "truth";
  if (c.observation.fromCamera() && from_image) {
    throw std::invalid_argument(
        "--target-from: an agent that sees the camera has no target position to replace");
  }
  if (c.observation.latent() && o.latent_model.empty()) {
    throw std::invalid_argument("a latent agent needs its autoencoder model");
  }
  EnvRequest r{agent_space, agent_space, std::min(c.num_envs, episodes), seed, from_image};
  requestCameraObservation(c, o.latent_model, r);
  // Under an appearance the scene changes per episode: no one background fits them all.
  r.episode_backgrounds = o.target_from == "classical" && c.env.randomised();
  TargetedEnv env = envs.makeTargetedEnv(c, r);
  std::vector<EpisodeOutcome> outcomes;
  EvalReport rep;
  if (from_image) {
    auto extractor = makeTargetExtractor(o.target_from, env, o.cnn_model);
    const vision::CylinderGeometry g = *env.geometry;
    ImageTargetEnv image(std::move(env.env), env.frame, std::move(extractor),
                         envs.goalOffsetInObs(), {0.02, -0.02, g.uprightCentreZ()},
                         env.episode_background);
    const TargetViews views{
        [&](int i) {
          const Eigen::Vector3d& t = image.trueTarget(i);
          return TargetXyz{t.x(), t.y(), t.z()};
        },
        [&](int i) { return std::string(vision::statusName(image.status(i))); }};
    outcomes = runEvaluation(agent, image, episodes, seed, &views);
    rep.image = image.stats();
  } else {
    outcomes = runEvaluation(agent, *env.env, episodes, seed);
  }
  std::vector<double> distances;
  distances.reserve(outcomes.size());
  for (const auto& e : outcomes) distances.push_back(e.distance);
  rep.touched = touchedCount(outcomes);

  rep.summary = summarize(distances, c.evaluation.thresholds);
  // What was done, not what was configured: without a replay there is nothing to refine on.
  rep.refine_iterations = agent.refinesActions() ? c.hp.refine_iterations : 0;
  if (c.hp.refine_iterations > 0 && rep.refine_iterations == 0) {
    std::fprintf(stderr,
                 "reach-agent: refine_iterations set but the replay holds fewer than 4 x "
                 "refine_neighbours transitions; evaluating the policy alone\n");
  }
  RunLabels labels = labelsFor(c, agent_space, training_episodes, agent.rewardFunction().threshold);
  labels.refine_iterations = rep.refine_iterations;
  if (from_image) labels.joints += ", image: " + imageRowLabel(o.target_from);
  if (c.env.randomised()) labels.joints += ", appearance " + c.env.appearance;
  rep.markdown = markdownTable(labels, rep.summary);
  fs::create_directories(o.out_dir);
  const fs::path d(o.out_dir);
  rep.json_path = (d / "eval.json").string();
  rep.markdown_path = (d / "eval.md").string();
  rep.targets_picture = (d / "eval_targets.png").string();
  writeFileAtomically(rep.json_path,
                      evaluationJson(labels, rep.summary, seed, outcomes, o.training_wall_time_s));
  writeFileAtomically(rep.markdown_path, rep.markdown);
  const std::string title = c.name + ": " + labels.algorithm + " joints " + labels.joints + ", " +
                            std::to_string(episodes) + " evaluation targets";
  writeTargetsPicture(rep.targets_picture, outcomes, title, env.base);
  if (!o.metrics_csv.empty() && fs::exists(o.metrics_csv)) {
    rep.curves_picture = (d / "learning_curves.png").string();
    writeLearningCurves(rep.curves_picture, readMetricsCsv(o.metrics_csv),
                        c.name + ": learning curves");
  }
  return rep;
}

CheckpointAgent loadCheckpointAgent(const std::string& dir, EnvProvider& envs,
                                    std::optional<int> refine_iterations, std::string latent_model,
                                    const std::vector<std::string>& extra_sets) {
  const auto located = CheckpointDir::locate(dir);
  if (!located) throw std::runtime_error("no checkpoint (MANIFEST.json) in " + dir);
  const auto files = CheckpointDir(*located).latest();
  if (!files) throw std::runtime_error("no checkpoint in " + *located);
  const std::string yaml = nn::loadBytes(files->config);
  // The override goes through the parser like --set, so the config checks still apply.
  std::vector<std::string> sets;
  if (refine_iterations) {
    sets.push_back("hyperparameters.refine_iterations=" + std::to_string(*refine_iterations));
    // An evaluation does not explore: refined exploration must not veto the policy alone.
    if (*refine_iterations == 0) sets.push_back("hyperparameters.refine_explore_fraction=0");
  }
  sets.insert(sets.end(), extra_sets.begin(), extra_sets.end());
  CheckpointAgent a;
  try {
    a.config = parseExperimentConfig(yaml, sets);
  } catch (const std::invalid_argument&) {
    rethrowConfigErrorFrom(files->config);
  }
  checkStageInConfig(*files, static_cast<int>(a.config.stages.size()));
  a.space = agentSpaceForStage(a.config, files->stage);
  a.episodes = files->episodes;
  a.run_dir = fs::path(*located).parent_path().string();
  a.latent_model = std::move(latent_model);
  if (a.config.observation.latent() && a.latent_model.empty()) {
    a.latent_model = latentModelOf(a.run_dir);
  }
  // The spec comes from an env of the final space; the agent's state from the checkpoint.
  auto probe = envs.makeEnv(a.config, a.envRequest());
  a.agent = makeAgent(a.config, probe->spec(), envs.goalOffsetInObs(), a.config.curriculum.start);
  probe.reset();
  a.agent->load(files->agent);
  return a;
}

EnvRequest CheckpointAgent::envRequest() const {
  EnvRequest r{space, space, 1, config.evaluation.seed};
  requestCameraObservation(config, latent_model, r);
  return r;
}

EvalReport evaluateCheckpoint(const std::string& dir, EnvProvider& envs, EvalOptions o) {
  CheckpointAgent a = loadCheckpointAgent(dir, envs, o.refine_iterations, o.latent_model, o.sets);
  o.latent_model = a.latent_model;
  if (o.out_dir.empty()) o.out_dir = (fs::path(a.run_dir) / "eval").string();
  if (o.metrics_csv.empty()) o.metrics_csv = metricsCsvOf(a.run_dir);
  return evaluateAgent(*a.agent, a.config, a.space, a.episodes, envs, o);
}

}  // namespace reach::agent
