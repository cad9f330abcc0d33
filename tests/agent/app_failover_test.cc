// reach-agent's whole training loop against real servers that die mid-run: a server killed
// (kill -9) and started again on its port, and one of two servers killed for good. Training
// must finish its episodes, count only real ones, and say in the log what happened.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#ifdef REACH_APP_WITH_SERVER
#include "reach/agent/reach_env_provider.h"
#include "reach/agent/trainer.h"
#include "reach/common/child_process.h"
#endif

namespace reach::agent {
namespace {

#ifdef REACH_APP_WITH_SERVER
using namespace std::chrono_literals;

// Small and quick, but long enough (a few seconds) for a server to die in the middle.
const char* kRun = R"(
name: failover_test
algorithm: td3
reward: dense
action_space: A1
episodes: 3000
num_envs: 8
seed: 3
hyperparameters: {hidden: [32, 32], batch_size: 32, buffer_size: 5000, learning_starts: 200,
                  gradient_steps: 8}
her: {strategy: future, k: 2}
curriculum: {type: none, threshold: 0.1}
evaluation: {episodes: 16, seed: 1}
checkpoint_every: 3000
metrics_every: 100
)";

LocalReachServer startServer(std::vector<std::string> args = {}) {
  args.insert(args.end(), {"--threads", "1", "--log-level", "warn"});
  return startLocalReachServer(REACH_SERVER_BIN, args, 30s);
}

// Episodes in the last row of a metrics CSV (0 before the first row).
long lastLoggedEpisode(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  if (last.empty() || last[0] < '0' || last[0] > '9') return 0;
  return std::stol(last.substr(0, last.find(',')));
}

struct FailoverRun {
  TrainOutcome outcome;
  std::string log;
  long killed_at = -1;  // episodes logged when the server was killed
};

// Trains kRun while `kill` runs once the metrics show 600 episodes.
template <typename Kill>
FailoverRun trainAndKill(const std::vector<std::string>& servers, const std::string& name,
                         Kill kill) {
  const auto out = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(out);
  ReachEnvProvider envs(servers);
  const ExperimentConfig c = parseExperimentConfig(kRun);
  TrainOptions o;
  o.out_dir = out.string();
  o.progress_stream = nullptr;
  FailoverRun run;
  std::atomic<bool> done{false};
  std::thread killer([&] {
    while (!done && lastLoggedEpisode(out / "metrics.csv") < 600) std::this_thread::sleep_for(5ms);
    if (done) return;
    run.killed_at = lastLoggedEpisode(out / "metrics.csv");
    kill();
  });
  testing::internal::CaptureStderr();
  std::exception_ptr error;
  try {
    run.outcome = train(c, kRun, envs, o);
  } catch (...) {
    error = std::current_exception();
  }
  done = true;
  killer.join();
  run.log = testing::internal::GetCapturedStderr();
  if (error) std::rethrow_exception(error);
  EXPECT_EQ(lastLoggedEpisode(out / "metrics.csv"), 3000) << "every 100th episode is logged";
  return run;
}

TEST(TrainingSurvivesServers, RestartOnTheSamePort) {
  auto server = startServer();
  std::unique_ptr<LocalReachServer> restarted;
  const FailoverRun run = trainAndKill({server.address}, "reach_app_failover_restart", [&] {
    server.process->kill();
    std::this_thread::sleep_for(300ms);
    restarted = std::make_unique<LocalReachServer>(
        startServer({"--listen", "127.0.0.1:" + std::to_string(server.port)}));
  });
  ASSERT_GT(run.killed_at, 0) << "training ended before the server was killed";
  EXPECT_LT(run.killed_at, 3000);
  ASSERT_TRUE(restarted);
  EXPECT_TRUE(run.outcome.completed);
  // One-step episodes: every env step ends one. The 8 in flight at the kill were dropped,
  // not counted, and trained on nothing.
  EXPECT_EQ(run.outcome.episodes, 3000);
  EXPECT_EQ(run.outcome.env_steps - run.outcome.episodes, 8);
  EXPECT_NE(run.log.find("lost " + server.address), std::string::npos) << run.log;
  EXPECT_NE(run.log.find("recovered 8 sessions"), std::string::npos) << run.log;
  EXPECT_TRUE(restarted->process->running()) << "the new server served the rest";
}

TEST(TrainingSurvivesServers, OneOfTwoDiesForGood) {
  auto a = startServer();
  auto b = startServer();
  const FailoverRun run =
      trainAndKill({a.address, b.address}, "reach_app_failover_two", [&] { b.process->kill(); });
  ASSERT_GT(run.killed_at, 0) << "training ended before the server was killed";
  EXPECT_TRUE(run.outcome.completed);
  // b held 4 of the 8 sessions: those 4 episodes were dropped; the last vector step may
  // then run past 3000 by up to 4 (the count is no longer a multiple of 8).
  EXPECT_EQ(run.outcome.env_steps - run.outcome.episodes, 4);
  EXPECT_GE(run.outcome.episodes, 3000);
  EXPECT_LT(run.outcome.episodes, 3008);
  EXPECT_NE(run.log.find("lost " + b.address), std::string::npos) << run.log;
  EXPECT_NE(run.log.find("move to the other servers"), std::string::npos) << run.log;
  EXPECT_TRUE(a.process->running());
}
#else
TEST(TrainingSurvivesServers, RestartOnTheSamePort) {
  GTEST_SKIP() << "built without reach_agent_env";
}
#endif

}  // namespace
}  // namespace reach::agent
