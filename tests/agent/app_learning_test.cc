// A short seeded run against a real headless reach-server: TD3 on joints 1-3 must learn to
// reach within 10 cm. Skipped when the build has no gRPC environment.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#ifdef REACH_APP_WITH_SERVER
#include "reach/agent/checkpoint_evaluation.h"
#include "reach/agent/reach_env_provider.h"
#include "reach/agent/trainer.h"
#include "reach/common/child_process.h"
#endif

namespace reach::agent {
namespace {

#ifdef REACH_APP_WITH_SERVER
const char* kTd3A1 = R"(
name: td3_a1_learning_test
algorithm: td3
reward: dense
action_space: A1
episodes: 6000
num_envs: 16
seed: 5
hyperparameters: {hidden: [128, 128], batch_size: 128, buffer_size: 20000, learning_starts: 500,
                  gradient_steps: 32, lr: 1.0e-3, exploration_noise: 0.1}
her: {strategy: future, k: 4}
curriculum: {type: consecutive, start: 0.2, count: 15, floor: 0.08}
evaluation: {episodes: 200, seed: 424242}
checkpoint_every: 6000
)";

TEST(LearnsOnReachServer, Td3OnA1ReachesTenCentimetres) {
  auto server = startLocalReachServer(REACH_SERVER_BIN, {"--threads", "1", "--log-level", "warn"},
                                      std::chrono::seconds(30));
  ReachEnvProvider envs({server.address});
  const ExperimentConfig c = parseExperimentConfig(kTd3A1);
  const auto out = std::filesystem::temp_directory_path() / "reach_app_learning_test";
  std::filesystem::remove_all(out);
  TrainOptions o;
  o.out_dir = out.string();
  o.progress_stream = nullptr;
  const TrainOutcome r = train(c, kTd3A1, envs, o);
  ASSERT_TRUE(r.completed);
  EvalOptions e;
  e.out_dir = (out / "eval").string();
  e.metrics_csv = r.metrics_csv;
  const EvalReport rep = evaluateAgent(*r.agent, c, r.agent_space, r.episodes, envs, e);
  std::printf("%s train %.1f s, avg distance %.4f m\n", rep.markdown.c_str(), r.session_time_s,
              rep.summary.mean_distance);
  // thresholds: 0.20 0.15 0.10 ...
  ASSERT_GE(rep.summary.thresholds.size(), 3u);
  EXPECT_DOUBLE_EQ(rep.summary.thresholds[2], 0.10);
  EXPECT_GE(rep.summary.success[2], 0.9);
  EXPECT_TRUE(std::filesystem::exists(rep.curves_picture));
}
#else
TEST(LearnsOnReachServer, Td3OnA1ReachesTenCentimetres) {
  GTEST_SKIP() << "built without reach_agent_env";
}
#endif

}  // namespace
}  // namespace reach::agent
