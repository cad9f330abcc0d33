// Latent agents (observation.source latent) against a real headless reach-server: the run
// trains its autoencoder on frames alone, the agent observes [end effector, joints, latent]
// and never the target's position, and a checkpoint evaluates with the run's encoder.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "reach/agent/experiment_config.h"
#include "scratch_dir.h"

#ifdef REACH_APP_WITH_SERVER
#include "reach/agent/checkpoint_evaluation.h"
#include "reach/agent/latent_model.h"
#include "reach/agent/reach_env_provider.h"
#include "reach/agent/trainer.h"
#include "reach/common/child_process.h"
#include "reach/common/observation_layout.h"
#endif

namespace reach::agent {
namespace {

namespace fs = std::filesystem;

const char* kLatentYaml = R"(
name: latent_test
algorithm: sac
reward: dense
action_space: A2
episodes: 240
num_envs: 8
seed: 5
observation: {source: latent, frames: 96, epochs: 2, points: 4}
hyperparameters: {learning_starts: 80, gradient_steps: 8, hidden: [32, 32], batch_size: 32}
her: {strategy: neighbour, k: 4, candidates: 64}
curriculum: {type: none}
evaluation: {episodes: 24, seed: 99}
checkpoint_every: 240
)";

TEST(LatentConfig, RefusesWhatWouldShowTheAgentTheTarget) {
  EXPECT_NO_THROW(parseExperimentConfig(kLatentYaml));
  const auto refused = [](const std::vector<std::string>& sets, const std::string& key) {
    try {
      parseExperimentConfig(kLatentYaml, sets);
      std::string all;
      for (const auto& set : sets) all += " " + set;
      ADD_FAILURE() << "accepted" << all;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refused({"her.strategy=future"}, "her.strategy");
  // Neighbour relabelling swaps whole observations: fine, in one-step episodes.
  EXPECT_NO_THROW(parseExperimentConfig(kLatentYaml, {"her.strategy=neighbour"}));
  refused({"her.strategy=neighbour", "max_tries=3"}, "her.strategy");
  // With critics that see the target (asymmetric), goal relabelling is theirs to use.
  EXPECT_NO_THROW(parseExperimentConfig(
      kLatentYaml, {"her.strategy=future", "observation.critic_sees_target=true"}));
  refused({"hyperparameters.refine_iterations=3"}, "hyperparameters.refine_iterations");
  refused({"observation.source=stereo"}, "observation.source");
  refused({"observation.frames=3"}, "observation.frames");
  EXPECT_FALSE(
      parseExperimentConfig(kLatentYaml, {"observation.source=truth"}).observation.latent());
}

#ifdef REACH_APP_WITH_SERVER
TEST(LatentAgent, TrainsOnFramesAloneAndNeverSeesTheTarget) {
  const fs::path out = test::scratchDir("latent_run");
  LocalReachServer server =
      startLocalReachServer(REACH_SERVER_BIN, {"--log-level", "warn"}, std::chrono::seconds(30));
  ReachEnvProvider envs({server.address});
  const ExperimentConfig c = parseExperimentConfig(kLatentYaml);
  TrainOptions o;
  o.out_dir = out.string();
  o.progress_stream = nullptr;
  const TrainOutcome r = train(c, kLatentYaml, envs, o);
  ASSERT_TRUE(r.completed);
  const std::string model = latentModelOf(out.string());
  ASSERT_TRUE(fs::exists(model));
  // Observation: end effector (3), joints (6), 4 points (8); the goal not in its input.
  EXPECT_EQ(r.agent->config().obs_dim, 3 + 6 + 8);
  EXPECT_FALSE(r.agent->config().actor_goal_input);
  EXPECT_FALSE(r.agent->config().critic_goal_input);

  // What the env gives: no row of any observation is the target's x or y, and the latent
  // differs between episodes whose targets differ.
  EnvRequest req{"A2", "A2", 8, 1234};
  req.latent_model = model;
  auto env = envs.makeEnv(c, req);
  rl::GoalObservationBatch obs;
  obs.resize(env->spec(), 8);
  std::vector<std::uint8_t> all(8, 1);
  std::vector<std::optional<std::uint64_t>> seeds(8);
  for (int i = 0; i < 8; ++i) seeds[i] = 100 + i;
  env->reset(all, seeds, obs);
  ASSERT_EQ(obs.observation.rows(), 17);
  for (int i = 0; i < 8; ++i) {
    for (int row = 0; row < 17; ++row) {
      for (int k = 0; k < 2; ++k) EXPECT_NE(obs.observation(row, i), obs.desired_goal(k, i));
    }
    EXPECT_EQ(obs.observation.col(i).head(3), obs.achieved_goal.col(i));
  }
  EXPECT_GT((obs.observation.bottomRows(8).col(0) - obs.observation.bottomRows(8).col(1)).norm(),
            1e-3);

  // Pixels: the frame, downsampled 3x, with the arm's observation alone.
  EnvRequest pix{"A2", "A2", 8, 1234};
  pix.pixel_downsample = 3;
  auto pixel_env = envs.makeEnv(c, pix);
  ASSERT_EQ(pixel_env->spec().pixel_width, 40);
  ASSERT_EQ(pixel_env->spec().obs_dim, 9);
  rl::GoalObservationBatch pobs;
  pobs.resize(pixel_env->spec(), 8);
  pixel_env->reset(all, seeds, pobs);
  ASSERT_EQ(pobs.pixels.size(), 8u * 40 * 40 * 3);
  // Different targets, different frames.
  EXPECT_FALSE(
      std::equal(pobs.pixels.begin(), pobs.pixels.begin() + 4800, pobs.pixels.begin() + 4800));

  // The run keeps its encoder: asked again, it is not retrained.
  const auto written = fs::last_write_time(model);
  EXPECT_EQ(prepareLatentModel(c, envs, out.string(), nullptr), model);
  EXPECT_EQ(fs::last_write_time(model), written);

  // A checkpoint evaluates with the run's encoder; a camera target has nothing to replace.
  EvalOptions e;
  e.out_dir = (out / "eval").string();
  const EvalReport rep = evaluateCheckpoint((out / "checkpoint").string(), envs, e);
  EXPECT_EQ(rep.summary.episodes, 24);
  e.target_from = "classical";
  EXPECT_THROW(evaluateCheckpoint((out / "checkpoint").string(), envs, e), std::invalid_argument);
  fs::remove_all(out);
}
#endif

}  // namespace
}  // namespace reach::agent
