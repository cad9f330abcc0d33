// The training loop on the toy arm: the curriculum callback moves agent and env together,
// and a run resumed from its checkpoint continues exactly as the uninterrupted run.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app_test_files.h"
#include "app_toy_provider.h"
#include "reach/agent/agent_factory.h"
#include "reach/agent/checkpoint.h"
#include "reach/agent/checkpoint_evaluation.h"
#include "reach/agent/curriculum_callback.h"
#include "reach/agent/run_lock.h"
#include "reach/agent/trainer.h"
#include "reach/common/atomic_file.h"
#include "scratch_dir.h"

namespace reach::agent {
namespace {

namespace fs = std::filesystem;
using test::quiet;
using test::slurp;

const char* kToyYaml = R"(
name: toy
algorithm: td3
reward: dense
action_space: A1
episodes: 240
num_envs: 4
seed: 3
hyperparameters: {hidden: [32, 32], batch_size: 32, buffer_size: 2000, learning_starts: 64,
                  gradient_steps: 2, lr: 1.0e-3}
her: {strategy: future, k: 4}
curriculum: {type: consecutive, start: 0.5, count: 2, floor: 0.1}
evaluation: {episodes: 20}
checkpoint_every: 120
metrics_every: 20
)";

// The metrics CSV without its wall-time column, which differs between runs.
std::string csvWithoutTimes(const fs::path& p) {
  std::stringstream in(slurp(p)), out;
  std::string line;
  while (std::getline(in, line)) out << line.substr(0, line.rfind(',')) << '\n';
  return out.str();
}

TEST(CurriculumCallback, ConsecutiveSuccessesLowerAgentAndEnvThresholds) {
  const ExperimentConfig c = parseExperimentConfig(kToyYaml);
  testing::ToyProvider toys;
  auto env = toys.makeEnv(c, {"A1", "A1", 2, 1});
  auto agent = makeAgent(c, env->spec(), toys.goalOffsetInObs(), 0.5);
  Curriculum curriculum(c.curriculum);
  TrainCounters counters;
  RollingStats rolling(10);
  CurriculumCallback cb(curriculum, *env, nullptr, counters, rolling);
  auto episode = [&](bool success, double d) { cb.onEpisodeEnd(*agent, {0, 1, d, success, 0}); };
  episode(true, 0.1);
  episode(false, 0.5);  // breaks the streak
  episode(true, 0.1);
  episode(false, 0.6);
  episode(true, 0.1);
  EXPECT_DOUBLE_EQ(agent->rewardFunction().threshold, 0.5);
  episode(true, 0.1);
  EXPECT_NEAR(agent->rewardFunction().threshold, 0.48, 1e-12);
  EXPECT_NEAR(env->rewardFunction().threshold, 0.48, 1e-12);
  EXPECT_EQ(cb.thresholdChanges(), 1);
  EXPECT_EQ(counters.episodes, 6);
  EXPECT_NEAR(rolling.successRate(), 4.0 / 6.0, 1e-12);
  EXPECT_NEAR(rolling.meanDistance(), 1.5 / 6.0, 1e-12);
  cb.stopAtStageEpisodes(7);
  EXPECT_TRUE(cb.onStep(*agent));
  episode(true, 0.1);
  EXPECT_FALSE(cb.onStep(*agent));
}

TEST(CurriculumCallback, EvaluationScheduleLowersAfterAGoodEvaluation) {
  // A threshold of 2 m covers the toy arm's whole workspace: every evaluation succeeds.
  const ExperimentConfig c = parseExperimentConfig(
      kToyYaml, {"curriculum={type: evaluation, start: 2.0, every_steps: 4, episodes: 8, "
                 "success_rate: 0.9, step: 0.5, floor: 1.0}"});
  testing::ToyProvider toys;
  auto env = toys.makeEnv(c, {"A1", "A1", 4, 1});
  auto eval_env = toys.makeEnv(c, {"A1", "A1", 4, 99});
  auto agent = makeAgent(c, env->spec(), toys.goalOffsetInObs(), 2.0);
  Curriculum curriculum(c.curriculum);
  TrainCounters counters;
  RollingStats rolling;
  CurriculumCallback cb(curriculum, *env, eval_env.get(), counters, rolling);
  agent->learn(*env, 4, &cb);
  EXPECT_DOUBLE_EQ(curriculum.threshold(), 1.5);
  EXPECT_DOUBLE_EQ(agent->rewardFunction().threshold, 1.5);
  EXPECT_DOUBLE_EQ(env->rewardFunction().threshold, 1.5);
  EXPECT_DOUBLE_EQ(eval_env->rewardFunction().threshold, 1.5);
  EXPECT_EQ(counters.episodes, 4);
}

TEST(Trainer, WritesMetricsAndCheckpointsAndLowersTheThreshold) {
  const fs::path out = test::scratchPath("metrics");
  const ExperimentConfig c = parseExperimentConfig(kToyYaml);
  testing::ToyProvider toys;
  const TrainOutcome r = train(c, kToyYaml, toys, quiet(out));
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.episodes, 240);
  EXPECT_EQ(r.env_steps, 240);
  EXPECT_GT(r.updates, 0);
  EXPECT_LT(r.final_threshold, 0.5);
  const auto rows = readMetricsCsv(r.metrics_csv);
  ASSERT_EQ(rows.size(), 12u);
  EXPECT_EQ(rows.front().episode, 20);
  EXPECT_EQ(rows.back().episode, 240);
  // Rows are written as episodes end, before that step's training round.
  EXPECT_GT(rows.back().updates, 0);
  EXPECT_LE(rows.back().updates, r.updates);
  EXPECT_LT(rows.back().threshold, 0.5);
  const auto files = CheckpointDir(r.checkpoint_dir).latest();
  ASSERT_TRUE(files.has_value());
  EXPECT_EQ(files->episodes, 240);
  EXPECT_EQ(files->generation, 2);
  EXPECT_EQ(slurp(files->config), kToyYaml);
}

TEST(Trainer, ResumedRunContinuesIdentically) {
  const ExperimentConfig full = parseExperimentConfig(kToyYaml);
  testing::ToyProvider toys;
  const fs::path a = test::scratchPath("continuous");
  const TrainOutcome whole = train(full, kToyYaml, toys, quiet(a));

  // A run stopped at the first checkpoint, then resumed with the full episode count.
  const fs::path b = test::scratchPath("resumed");
  const std::string first_yaml = applyOverrides(kToyYaml, {"episodes=120"});
  const TrainOutcome first = train(parseExperimentConfig(first_yaml), first_yaml, toys, quiet(b));
  EXPECT_EQ(first.episodes, 120);
  EXPECT_NE(first.agent->parameterVector(), whole.agent->parameterVector());
  const TrainOutcome resumed = train(full, kToyYaml, toys, quiet(b, true));

  EXPECT_EQ(resumed.episodes, whole.episodes);
  EXPECT_EQ(resumed.updates, whole.updates);
  EXPECT_EQ(resumed.final_threshold, whole.final_threshold);
  EXPECT_EQ(resumed.agent->parameterVector(), whole.agent->parameterVector());
  EXPECT_EQ(csvWithoutTimes(resumed.metrics_csv), csvWithoutTimes(whole.metrics_csv));
}

// Checkpoints cut a run into learn() calls; the run must not notice: one checkpoint at the end
// or one every 40 episodes, the same agent bit for bit.
TEST(Trainer, CheckpointingDoesNotChangeARun) {
  testing::ToyProvider toys;
  const auto run = [&](const char* every, const char* name) {
    const std::string yaml = applyOverrides(kToyYaml, {std::string("checkpoint_every=") + every});
    return train(parseExperimentConfig(yaml), yaml, toys, quiet(test::scratchPath(name)));
  };
  const TrainOutcome once = run("240", "ckpt_once");
  const TrainOutcome often = run("40", "ckpt_often");
  EXPECT_EQ(often.updates, once.updates);
  EXPECT_EQ(often.agent->parameterVector(), once.agent->parameterVector());
  EXPECT_EQ(csvWithoutTimes(often.metrics_csv), csvWithoutTimes(once.metrics_csv));
}

TEST(Trainer, InterruptWritesACheckpointToResumeFrom) {
  const ExperimentConfig c = parseExperimentConfig(kToyYaml);
  testing::ToyProvider toys;
  const fs::path out = test::scratchPath("interrupt");
  std::atomic<bool> stop{true};
  TrainOptions o = quiet(out);
  o.interrupt = &stop;
  const TrainOutcome cut = train(c, kToyYaml, toys, o);
  EXPECT_FALSE(cut.completed);
  EXPECT_EQ(cut.episodes, 4);  // one vector step of four envs
  EXPECT_EQ(CheckpointDir(cut.checkpoint_dir).latest()->episodes, 4);
  const TrainOutcome rest = train(c, kToyYaml, toys, quiet(out, true));
  EXPECT_TRUE(rest.completed);
  EXPECT_EQ(rest.episodes, 240);
}

TEST(Trainer, StagesContinueOrRestartTheAgent) {
  std::string yaml = kToyYaml;
  const std::string single = "action_space: A1\nepisodes: 240\n";
  yaml.replace(yaml.find(single), single.size(),
               "stages:\n  - {action_space: A1, episodes: 40}\n"
               "  - {action_space: A1, episodes: 40, init_from_previous: true}\n"
               "  - {action_space: A1, episodes: 40, init_from_previous: false}\n");
  const ExperimentConfig c = parseExperimentConfig(yaml);
  testing::ToyProvider toys;
  const TrainOutcome r = train(c, yaml, toys, quiet(test::scratchPath("stages")));
  EXPECT_EQ(r.episodes, 120);
  // The third stage restarted: its fresh agent has seen only its own 40 episodes.
  EXPECT_EQ(r.env_steps, 40);
  EXPECT_EQ(toys.envsMade(), 3);
}

// reach-agent eval --refine-iterations N and --set: the overrides go through the config checks,
// and 0 iterations evaluate the policy alone even where the config also explores refined.
TEST(Checkpoint, EvaluationOverridesTheConfig) {
  std::string yaml = kToyYaml;
  const std::string lr = "lr: 1.0e-3}";
  yaml.replace(yaml.find(lr), lr.size(),
               "lr: 1.0e-3, refine_iterations: 3, refine_neighbours: 8,\n"
               "                  refine_explore_fraction: 0.5}");
  const fs::path out = test::scratchPath("refine_override");
  testing::ToyProvider toys;
  const TrainOutcome r = train(parseExperimentConfig(yaml), yaml, toys, quiet(out));
  ASSERT_TRUE(r.completed);
  EvalOptions o;
  o.out_dir = (out / "eval").string();
  EXPECT_EQ(evaluateCheckpoint(r.checkpoint_dir, toys, o).refine_iterations, 3);
  o.refine_iterations = 0;
  EXPECT_EQ(evaluateCheckpoint(r.checkpoint_dir, toys, o).refine_iterations, 0);
  o.refine_iterations = 101;  // out of range: the parser's error, not a silent value
  EXPECT_THROW(evaluateCheckpoint(r.checkpoint_dir, toys, o), std::invalid_argument);
  // reach-agent eval --set: any value of the checkpoint's config, through the same checks.
  EXPECT_FALSE(loadCheckpointAgent(r.checkpoint_dir, toys).config.hp.refine_restart);
  EXPECT_TRUE(loadCheckpointAgent(r.checkpoint_dir, toys, std::nullopt, {},
                                  {"hyperparameters.refine_restart=true"})
                  .config.hp.refine_restart);
  o.refine_iterations = std::nullopt;
  o.sets = {"hyperparameters.refine_restart=maybe"};
  EXPECT_THROW(evaluateCheckpoint(r.checkpoint_dir, toys, o), std::invalid_argument);
}

TEST(Checkpoint, HalfWrittenGenerationIsIgnoredAndDamageDetected) {
  const fs::path d = test::scratchPath("manifest");
  CheckpointDir dir(d.string());
  auto write = [&](const std::string& agent_bytes) {
    return dir.write(
        10, 0, [&](const std::string& p) { std::ofstream(p) << agent_bytes; }, "state",
        "name: x\n");
  };
  const CheckpointFiles one = write("agent one");
  // A crash while writing generation 2: its files exist, the manifest still names 1.
  std::ofstream(d / "agent-000002.bin") << "partial";
  EXPECT_EQ(dir.latest()->generation, 1);
  EXPECT_EQ(slurp(dir.latest()->agent), "agent one");
  const CheckpointFiles two = write("agent two!");
  EXPECT_EQ(two.generation, 2);
  EXPECT_FALSE(fs::exists(one.agent));
  // A flipped bit keeps the size: the manifest's checksum catches it, naming the file.
  std::string flipped = slurp(two.state);
  flipped[2] ^= 0x04;
  std::ofstream(two.state, std::ios::binary | std::ios::trunc) << flipped;
  try {
    dir.latest();
    ADD_FAILURE() << "a damaged state file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("damaged"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("state-000002.bin"), std::string::npos) << e.what();
  }
  std::ofstream(two.agent) << "cut";
  EXPECT_THROW(dir.latest(), std::runtime_error);
  std::ofstream(d / "MANIFEST.json", std::ios::trunc) << "{\"format\": 3}";
  EXPECT_THROW(dir.latest(), std::runtime_error);
  std::ofstream(d / "MANIFEST.json", std::ios::trunc) << "[1, 2";
  EXPECT_THROW(dir.latest(), std::runtime_error);
  EXPECT_EQ(CheckpointDir::locate(d.parent_path().string() + "/" + d.filename().string()),
            d.string());
}

// A disk that fills up while a checkpoint is written (here a file size limit, which fails the
// write as ENOSPC would): a clear error, and the previous checkpoint still complete.
TEST(Checkpoint, DiskFullKeepsThePreviousCheckpoint) {
  const fs::path d = test::scratchPath("diskfull");
  CheckpointDir dir(d.string());
  const auto write = [&](const std::string& agent_bytes) {
    return dir.write(
        10, 0, [&](const std::string& p) { writeFileAtomically(p, agent_bytes); }, "state",
        "name: x\n");
  };
  write("agent one");
  struct rlimit old {};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of a signal
  struct rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string error;
  try {
    write(std::string(100000, 'x'));
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(error.find("cannot write"), std::string::npos) << error;
  EXPECT_NE(error.find("agent-000002.bin"), std::string::npos) << error;
  const auto files = dir.latest();
  ASSERT_TRUE(files);
  EXPECT_EQ(files->generation, 1);
  EXPECT_EQ(slurp(files->agent), "agent one");
}

// One trainer per run folder: a second is refused at once, naming the holder; the hold ends
// with its owner.
TEST(RunFolderLock, ASecondHolderIsRefusedNamingTheFirst) {
  const fs::path d = test::scratchPath("lock");
  {
    const RunFolderLock first(d.string());
    try {
      RunFolderLock second(d.string());
      ADD_FAILURE() << "two holds on one run folder";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("in use by process " + std::to_string(::getpid())), std::string::npos)
          << what;
      EXPECT_NE(what.find(d.string()), std::string::npos) << what;
    }
  }
  EXPECT_NO_THROW(RunFolderLock again(d.string()));
}

}  // namespace
}  // namespace reach::agent
