// reach-agent: trains TD3/SAC/DDPG agents against reach-server and evaluates them.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <thread>
#include <vector>

#include "reach/agent/checkpoint.h"
#include "reach/agent/checkpoint_evaluation.h"
#include "reach/agent/experiment_config.h"
#include "reach/agent/latent_model.h"
#include "reach/agent/reach_env_provider.h"
#include "reach/agent/report.h"
#include "reach/agent/trainer.h"
#include "reach/common/atomic_file.h"
#include "reach/common/child_process.h"
#include "reach/common/rpc_security.h"
#include "reach/nn/binary_io.h"

namespace {

std::atomic<bool> g_interrupt{false};

extern "C" void onSignal(int) { g_interrupt.store(true); }

struct CommonArgs {
  std::vector<std::string> servers;
  std::optional<std::uint64_t> seed;
  std::string out;
  // Unset: training leaves one core to the learner, which trains while the server steps
  // (2 cores: 42 s for the default job against 47 s with a 2-thread server); evaluation
  // gives the server every core.
  std::optional<int> local_threads;
  reach::rpc::ClientSecurity security;  // for --server; the token is read after parsing
  std::string token_file;
};

// --tls-* and --token-file for remote servers (docs/remote.md).
void addSecurityOptions(CLI::App& sub, CommonArgs& c) {
  auto& s = c.security;
  sub.add_option("--tls-ca", s.tls_ca_file, "PEM CA that signed the servers' certificates: TLS")
      ->check(CLI::ExistingFile);
  sub.add_option("--tls-cert", s.tls_cert_file, "PEM client certificate (servers that verify)")
      ->check(CLI::ExistingFile);
  sub.add_option("--tls-key", s.tls_key_file, "PEM private key of --tls-cert")
      ->check(CLI::ExistingFile);
  sub.add_option("--tls-server-name", s.tls_server_name,
                 "name the server certificates must carry (default: each --server host)");
  sub.add_option("--token-file", c.token_file,
                 "file with the servers' shared token (default: $REACH_TOKEN if set)")
      ->check(CLI::ExistingFile);
}

// The token, checked TLS options; security options only make sense with --server (the local
// server is plaintext on loopback; it inherits REACH_TOKEN and then checks it).
void resolveSecurity(CommonArgs& c) {
  const bool given = c.security.tls() || !c.security.tls_cert_file.empty() ||
                     !c.security.tls_server_name.empty() || !c.token_file.empty();
  if (given && c.servers.empty()) {
    throw std::runtime_error("--tls-* and --token-file apply to --server; give one");
  }
  c.security.validate();
  c.security.token = reach::rpc::loadToken(c.token_file);
}

// The servers to use: the given ones, or a local headless reach-server for this run.
struct Servers {
  std::optional<reach::LocalReachServer> local;
  std::vector<std::string> addresses;
};

enum Use { kTraining, kEvaluation };
int localThreads(Use use) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  return use == kTraining ? std::max(1, cores - 1) : cores;
}

Servers connect(const std::vector<std::string>& given, int local_threads) {
  Servers s;
  if (!given.empty()) {
    s.addresses = given;
    return s;
  }
  // Started from the main thread, which lives as long as the process: a crashed trainer
  // takes its server with it.
  reach::ChildProcess::Options options;
  options.kill_with_parent = true;
  s.local = reach::startLocalReachServer(
      "",
      {"--threads", std::to_string(local_threads), "--max-sessions", "512", "--log-level", "warn"},
      std::chrono::seconds(30), options);
  std::fprintf(stderr, "reach-agent: started local reach-server on %s\n", s.local->address.c_str());
  s.addresses = {s.local->address};
  return s;
}

// |estimate - true target| over the counted episodes (all, and those whose frame was found).
void printExtractionErrors(const reach::agent::ImageTargetStats& s) {
  for (const bool found_only : {false, true}) {
    std::vector<double> e;
    for (std::size_t k = 0; k < s.errors.size(); ++k) {
      if (!found_only || s.found[k]) e.push_back(s.errors[k]);
    }
    if (e.empty()) continue;
    std::sort(e.begin(), e.end());
    double sum = 0;
    for (double v : e) sum += v;
    std::printf("target error %s: mean %.2f mm, median %.2f, p95 %.2f, max %.2f (%zu episodes)\n",
                found_only ? "(frames found)" : "(all episodes)", 1e3 * sum / e.size(),
                1e3 * e[e.size() / 2], 1e3 * e[std::min(e.size() - 1, e.size() * 95 / 100)],
                1e3 * e.back(), e.size());
  }
}

void printReport(const reach::agent::EvalReport& r) {
  std::printf("\n%s\n", r.markdown.c_str());
  std::printf("average distance %.4f m (std %.4f, median %.4f) over %d episodes\n",
              r.summary.mean_distance, r.summary.std_distance, r.summary.median_distance,
              r.summary.episodes);
  std::printf("%d of the %d final reaches ended touching the table\n", r.touched,
              r.summary.episodes);
  if (r.refine_iterations > 0) {
    std::printf(
        "actions refined on the replay's local model (%d steps; "
        "reach-agent eval --refine-iterations 0: the policy alone)\n",
        r.refine_iterations);
  }
  std::printf("evaluation: %s\n            %s\npictures:   %s\n", r.json_path.c_str(),
              r.markdown_path.c_str(), r.targets_picture.c_str());
  if (!r.curves_picture.empty()) std::printf("            %s\n", r.curves_picture.c_str());
  if (r.image) {
    std::printf("target from the camera: %d episodes, %d frames declined, %.0f us per frame\n",
                r.image->episodes, r.image->declined(),
                r.image->episodes ? 1e6 * r.image->extract_seconds / r.image->episodes : 0.0);
    printExtractionErrors(*r.image);
  }
}

// Where an evaluated agent's target comes from.
struct ImageArgs {
  std::string target_from = "truth";
  std::string cnn_model;
  std::string appearance;  // empty: the checkpoint config's env.appearance
};

struct TrainArgs {
  std::string config;
  bool resume = false;
  std::optional<std::int64_t> episodes;
  std::vector<std::string> sets;
  bool skip_eval = false;
  std::optional<int> learner_threads;
};

// The experiment: its YAML from --config, or from the checkpoint on --resume, with --set,
// --seed and --episodes on top (the text the checkpoints keep), and that YAML parsed. Errors
// name the file the config came from.
struct Experiment {
  std::string yaml;
  reach::agent::ExperimentConfig config;
};

Experiment experimentOf(const TrainArgs& t, const CommonArgs& c, const std::string& out) {
  std::string yaml, source = t.config;
  if (t.resume && t.config.empty()) {
    const auto files = reach::agent::CheckpointDir(reach::agent::checkpointDirOf(out)).latest();
    if (!files) throw std::runtime_error("--resume: no checkpoint under " + out);
    yaml = reach::nn::loadBytes(files->config);
    source = files->config;
  } else {
    yaml = reach::agent::readTextFile(t.config);
  }
  std::vector<std::string> sets = t.sets;
  if (c.seed) sets.push_back("seed=" + std::to_string(*c.seed));
  try {
    if (t.episodes) {
      sets.push_back(reach::agent::totalEpisodesOverride(reach::agent::applyOverrides(yaml, sets),
                                                         *t.episodes));
    }
    Experiment e;
    e.yaml = reach::agent::applyOverrides(yaml, sets);
    e.config = reach::agent::parseExperimentConfig(e.yaml);
    return e;
  } catch (const std::invalid_argument&) {
    reach::agent::rethrowConfigErrorFrom(source);
  }
}

int trainAndEvaluate(const TrainArgs& t, const CommonArgs& c, const std::string& out,
                     const reach::agent::RunFolderLock& lock, reach::agent::RunStatusFile& status);

int runTrain(const TrainArgs& t, const CommonArgs& c) {
  using namespace reach::agent;
  if (t.config.empty() && !t.resume) throw std::runtime_error("train: --config is required");
  std::string out = c.out;
  if (out.empty()) {
    if (t.config.empty()) throw std::runtime_error("--resume without --config needs --out");
    out = "runs/" + std::filesystem::path(t.config).stem().string();
  }
  // Before anything slow: a second trainer on this folder is refused at once.
  const RunFolderLock lock(out);
  RunStatusFile status(out);
  try {
    return trainAndEvaluate(t, c, out, lock, status);
  } catch (const std::exception& e) {
    status.finish("failed", e.what());
    throw;
  }
}

int trainAndEvaluate(const TrainArgs& t, const CommonArgs& c, const std::string& out,
                     const reach::agent::RunFolderLock& lock, reach::agent::RunStatusFile& status) {
  using namespace reach::agent;
  const auto [yaml, config] = experimentOf(t, c, out);
  status.setExperiment(config.name, algorithmLabel(config));
  Servers servers = connect(c.servers, c.local_threads.value_or(localThreads(kTraining)));
  ReachEnvProvider envs(servers.addresses, c.security);
  TrainOptions o;
  o.out_dir = out;
  o.resume = t.resume;
  o.lock = &lock;
  o.interactive_progress = isatty(fileno(stderr)) != 0;
  o.interrupt = &g_interrupt;
  o.status = &status;
  // The learner's second thread works only while the server is idle: the default job trains
  // in less wall time on 2 cores (docs/benchmarks.md).
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  o.second_thread = t.learner_threads.value_or(cores >= 2 ? 2 : 1) >= 2;
  std::fprintf(stderr, "reach-agent: %s (%s, %lld episodes) -> %s\n", config.name.c_str(),
               algorithmName(config.algorithm), static_cast<long long>(config.totalEpisodes()),
               out.c_str());
  TrainOutcome r = train(config, yaml, envs, o);
  std::fprintf(stderr,
               "reach-agent: %s after %lld episodes, %lld env steps, %lld updates in %.1f s "
               "(this run %.1f s); threshold %.3f m; checkpoint %s\n",
               r.completed ? "finished" : "interrupted", static_cast<long long>(r.episodes),
               static_cast<long long>(r.env_steps), static_cast<long long>(r.updates),
               r.wall_time_s, r.session_time_s, r.final_threshold, r.checkpoint_dir.c_str());
  if (r.completed && r.episodes != config.totalEpisodes()) {
    std::fprintf(stderr,
                 "reach-agent: %lld episodes where the config asks for %lld: a stage ends with "
                 "the step of its %d sessions that reaches its count, and every episode of that "
                 "step is kept\n",
                 static_cast<long long>(r.episodes), static_cast<long long>(config.totalEpisodes()),
                 config.num_envs);
  }
  if (!r.completed) {
    std::fprintf(stderr, "reach-agent: continue with --resume --out %s\n", out.c_str());
    status.finish("interrupted");
    return 130;
  }
  if (t.skip_eval) {
    status.finish("finished");
    return 0;
  }
  status.finish("evaluating");
  EvalOptions e;
  e.out_dir = (std::filesystem::path(out) / "eval").string();
  e.metrics_csv = r.metrics_csv;
  e.training_wall_time_s = r.wall_time_s;
  e.seed = std::nullopt;
  if (config.observation.latent()) e.latent_model = latentModelOf(out);
  printReport(evaluateAgent(*r.agent, config, r.agent_space, r.episodes, envs, e));
  status.finish("finished");
  return 0;
}

int runEval(const std::string& checkpoint, std::optional<int> episodes,
            std::optional<int> refine_iterations, const std::vector<std::string>& sets,
            const ImageArgs& image, const CommonArgs& c) {
  using namespace reach::agent;
  Servers servers = connect(c.servers, c.local_threads.value_or(localThreads(kEvaluation)));
  ReachEnvProvider envs(servers.addresses, c.security);
  EvalOptions e;
  e.out_dir = c.out;
  e.episodes = episodes;
  e.seed = c.seed;
  e.refine_iterations = refine_iterations;
  e.sets = sets;
  // Through the config parser like --set, so the same checks apply.
  if (!image.appearance.empty()) e.sets.push_back("env.appearance=" + image.appearance);
  e.target_from = image.target_from;
  e.cnn_model = image.cnn_model;
  printReport(evaluateCheckpoint(checkpoint, envs, e));
  return 0;
}

// Exit 1 when not one finished run was found (the runs left out are listed either way).
int runReport(const std::string& runs, std::string out) {
  using namespace reach::agent;
  if (out.empty()) out = (std::filesystem::path(runs) / "report.md").string();
  const ReproductionReport r = collectRuns(runs);
  const std::string md = reproductionMarkdown(r);
  reach::writeFileAtomically(out, md);
  std::printf("%s\nreport: %s\n", md.c_str(), out.c_str());
  return r.experiments.empty() ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reach-agent: reinforcement learning for the Reach arm (TD3, SAC, DDPG + HER)"};
  app.require_subcommand(1);
  CommonArgs common;
  TrainArgs targs;
  auto* train = app.add_subcommand("train", "train an experiment, then evaluate it");
  train->add_option("--config", targs.config, "experiment YAML (rl_client/experiments/)")
      ->check(CLI::ExistingFile);
  train->add_option("--server", common.servers,
                    "reach-server HOST:PORT, or dns:///NAME:PORT for each address of NAME "
                    "(repeat to spread sessions); none: start a local one");
  train
      ->add_option("--local-threads", common.local_threads,
                   "BatchStep threads of the local reach-server (default: cores - 1)")
      ->check(CLI::Range(1, 256));
  train->add_option("--out", common.out, "run directory (default runs/<config name>)");
  train->add_flag("--resume", targs.resume, "continue from the run directory's checkpoint");
  train->add_option("--seed", common.seed, "training seed (overrides the config)");
  train->add_option("--episodes", targs.episodes, "total training episodes")
      ->check(CLI::PositiveNumber);
  train->add_option("--set", targs.sets, "override a config value: key.path=value");
  train->add_flag("--skip-eval", targs.skip_eval, "no evaluation at the end");
  train
      ->add_option("--learner-threads", targs.learner_threads,
                   "1, or 2: twin critics and refinements on a second thread, the same run "
                   "(default: 2 on a machine with 2 cores or more)")
      ->check(CLI::Range(1, 2));
  addSecurityOptions(*train, common);

  std::string checkpoint;
  std::optional<int> eval_episodes, refine_iterations;
  auto* eval = app.add_subcommand("eval", "evaluate a checkpoint on fixed targets");
  eval->add_option("--checkpoint", checkpoint, "run or checkpoint directory")->required();
  eval->add_option("--episodes", eval_episodes, "evaluation episodes (default: config, 500)")
      ->check(CLI::PositiveNumber);
  eval->add_option("--server", common.servers,
                   "reach-server HOST:PORT or dns:///NAME:PORT; none: a local one");
  eval->add_option("--seed", common.seed, "evaluation seed (default: the config's)");
  eval->add_option("--refine-iterations", refine_iterations,
                   "local-model refinement steps per action (default: the config's; 0: the "
                   "policy alone)")
      ->check(CLI::Range(0, 100));
  std::vector<std::string> eval_sets;
  eval->add_option("--set", eval_sets,
                   "override a value of the checkpoint's config: key.path=value (e.g. "
                   "hyperparameters.refine_restart=true)");
  eval->add_option("--local-threads", common.local_threads,
                   "BatchStep threads of the local reach-server (default: cores - 1)")
      ->check(CLI::Range(1, 256));
  eval->add_option("--out", common.out, "report directory (default <run>/eval)");
  ImageArgs image;
  eval->add_option("--target-from", image.target_from,
                   "the agent's target: truth (the simulator's), or from the top-view camera "
                   "by classical extraction or a trained cnn")
      ->check(CLI::IsMember({"truth", "classical", "cnn"}));
  eval->add_option("--cnn-model", image.cnn_model,
                   "the CNN extractor's model file (reach-vision "
                   "train-cnn)");
  eval->add_option("--appearance", image.appearance,
                   "the sessions' appearance randomisation: none, mild or strong (default: the "
                   "checkpoint config's env.appearance)")
      ->check(CLI::IsMember({"none", "mild", "strong"}));
  addSecurityOptions(*eval, common);

  std::string report_runs, report_out;
  auto* report = app.add_subcommand(
      "report", "the paper's results table from finished runs (RUNS/<experiment>/seed<N>/)");
  report->add_option("--runs", report_runs, "directory of experiment run directories")
      ->required()
      ->check(CLI::ExistingDirectory);
  report->add_option("--out", report_out, "Markdown file (default RUNS/report.md)");
  CLI11_PARSE(app, argc, argv);

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  // Past a file size limit a write then fails with EFBIG, reported like a full disk, instead
  // of the process dying without a word.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    if (!*report) resolveSecurity(common);
    if (*train) return runTrain(targs, common);
    if (*report) return runReport(report_runs, report_out);
    return runEval(checkpoint, eval_episodes, refine_iterations, eval_sets, image, common);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reach-agent: %s\n", e.what());
    return 1;
  }
}
