// Experiment YAML: every shipped experiment parses, errors name the key, overrides apply.
#include <gtest/gtest.h>

#include <filesystem>

#include "reach/agent/agent_factory.h"
#include "reach/agent/experiment_config.h"

namespace reach::agent {
namespace {

std::string errorOf(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    parseExperimentConfig(yaml, sets);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ExperimentConfig, EveryShippedExperimentParses) {
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(REACH_EXPERIMENTS_DIR)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const ExperimentConfig c = loadExperimentConfig(e.path().string());
    EXPECT_EQ(c.name, e.path().stem().string());
    EXPECT_GT(c.totalEpisodes(), 0);
    ++files;
  }
  // default, 15 paper rows, the custom TD3, three DDPG thresholds, the latent and the two
  // pixel agents.
  EXPECT_EQ(files, 23);
}

TEST(ExperimentConfig, DefaultIsTheBestPaperRowSetup) {
  const ExperimentConfig c =
      loadExperimentConfig(std::string(REACH_EXPERIMENTS_DIR) + "/default.yaml");
  EXPECT_EQ(c.algorithm, Algorithm::kSac);
  EXPECT_EQ(c.reward, "sparse");
  ASSERT_EQ(c.stages.size(), 1u);
  EXPECT_EQ(c.stages[0].action_space, "A3");
  EXPECT_EQ(c.totalEpisodes(), 18000);
  EXPECT_EQ(c.her.strategy, "future");
  EXPECT_EQ(c.her.k, 4);
  // Threshold scheduling on noise-free evaluations: the consecutive-success schedule stalled
  // at 2-3 cm in the tuning runs.
  EXPECT_EQ(c.curriculum.type, CurriculumType::kEvaluation);
  EXPECT_EQ(c.hp.refine_iterations, 3);   // final actions refined on the replay
  EXPECT_TRUE(c.hp.refine_restart);       // and from the replay's best outcome
  EXPECT_TRUE(c.hp.refine_contact_free);  // on models of reaches that met no table
  EXPECT_TRUE(c.hp.refine_anchor);        // through the nearest neighbour's outcome
}

TEST(ExperimentConfig, ReadsEverySection) {
  const ExperimentConfig c = parseExperimentConfig(R"(
name: t
algorithm: td3
reward: extra_dense
hyperparameters: {lr: 0.002, batch_size: 32, buffer_size: 500, hidden: [64, 32], gamma: 0.9}
her: {strategy: final, k: 2}
stages:
  - {action_space: A1, episodes: 100}
  - {action_space: A3, episodes: 50, init_from_previous: true}
curriculum: {type: evaluation, start: 0.15, every_steps: 300, episodes: 20, success_rate: 0.9,
             step: 0.03, floor: 0.05}
evaluation: {episodes: 40, seed: 5, thresholds: [0.1, 0.05]}
num_envs: 4
max_tries: 3
checkpoint_every: 25
)");
  EXPECT_EQ(c.algorithm, Algorithm::kTd3);
  EXPECT_DOUBLE_EQ(c.hp.actor_lr, 0.002);
  EXPECT_DOUBLE_EQ(c.hp.critic_lr, 0.002);
  EXPECT_EQ(c.hp.batch_size, 32);
  EXPECT_EQ(c.hp.hidden, (std::vector<int>{64, 32}));
  EXPECT_EQ(c.her.strategy, "final");
  ASSERT_EQ(c.stages.size(), 2u);
  EXPECT_FALSE(c.stages[0].init_from_previous);
  EXPECT_TRUE(c.stages[1].init_from_previous);
  EXPECT_EQ(c.totalEpisodes(), 150);
  EXPECT_EQ(c.curriculum.type, CurriculumType::kEvaluation);
  EXPECT_DOUBLE_EQ(c.curriculum.large_step, 0.03);
  EXPECT_DOUBLE_EQ(c.curriculum.small_step, 0.03);
  EXPECT_EQ(c.curriculum.every_steps, 300);
  EXPECT_EQ(c.evaluation.thresholds, (std::vector<double>{0.1, 0.05}));
  EXPECT_EQ(c.max_tries, 3);
  EXPECT_DOUBLE_EQ(c.physics_rate_hz, 0.0);
  EXPECT_DOUBLE_EQ(parseExperimentConfig("physics_rate_hz: 120\n").physics_rate_hz, 120.0);
}

TEST(ExperimentConfig, UnknownKeysAreErrorsWithTheirPath) {
  EXPECT_NE(errorOf("algorithm: sac\nlearning_rate: 1\n").find("learning_rate: unknown key"),
            std::string::npos);
  EXPECT_NE(errorOf("hyperparameters: {batchsize: 3}\n").find("hyperparameters.batchsize"),
            std::string::npos);
  EXPECT_NE(errorOf("curriculum: {type: consecutive, every_steps: 3}\n")
                .find("curriculum.every_steps: unknown key"),
            std::string::npos);
  EXPECT_NE(
      errorOf("stages: [{action_space: A1, episodes: 3, joints: 2}]\n").find("stages.0.joints"),
      std::string::npos);
}

TEST(ExperimentConfig, BadValuesAreErrors) {
  EXPECT_NE(errorOf("algorithm: ppo\n").find("algorithm: must be"), std::string::npos);
  EXPECT_NE(errorOf("hyperparameters: {gamma: 1.5}\n").find("hyperparameters.gamma"),
            std::string::npos);
  EXPECT_NE(errorOf("hyperparameters: {batch_size: many}\n").find("bad value"), std::string::npos);
  EXPECT_NE(errorOf("hyperparameters: {batch_size: 100, buffer_size: 50}\n").find("buffer_size"),
            std::string::npos);
  EXPECT_NE(errorOf("action_space: A7\n").find("action_space"), std::string::npos);
  EXPECT_NE(errorOf("reward: shaped\n").find("reward"), std::string::npos);
  EXPECT_NE(errorOf("her: {strategy: past}\n").find("her.strategy"), std::string::npos);
  EXPECT_NE(errorOf("curriculum: {start: 0.05, floor: 0.1}\n").find("curriculum.floor"),
            std::string::npos);
  EXPECT_NE(errorOf("hyperparameters: {entropy_coef: -1}\n").find("entropy_coef"),
            std::string::npos);
  EXPECT_NE(errorOf("episodes: 10\nstages: [{action_space: A1, episodes: 3}]\n").find("stages"),
            std::string::npos);
  EXPECT_NE(errorOf("num_envs: 0\n").find("num_envs"), std::string::npos);
  EXPECT_NE(errorOf("physics_rate_hz: 30\n").find("physics_rate_hz"), std::string::npos);
  EXPECT_NE(errorOf("sim_timeout_s: -1\n").find("sim_timeout_s"), std::string::npos);
}

TEST(ExperimentConfig, AppearanceIsAnEnvKeyWithItsPresets) {
  EXPECT_EQ(parseExperimentConfig("name: x\n").env.appearance, "none");
  EXPECT_FALSE(parseExperimentConfig("name: x\n").env.randomised());
  const ExperimentConfig c = parseExperimentConfig(
      "env: {appearance: strong, appearance_redraw_per_reset: true, "
      "hide_camera_perturbation: true}\n");
  EXPECT_EQ(c.env.appearance, "strong");
  EXPECT_TRUE(c.env.appearance_redraw_per_reset);
  EXPECT_TRUE(c.env.hide_camera_perturbation);
  EXPECT_EQ(parseExperimentConfig("name: x\n", {"env.appearance=mild"}).env.appearance, "mild");
  const std::string bad = errorOf("env: {appearance: harsh}\n");
  EXPECT_NE(bad.find("env.appearance: must be none, mild or strong"), std::string::npos) << bad;
  EXPECT_NE(errorOf("name: x\n", {"env.appearance=loud"}).find("env.appearance"),
            std::string::npos);
  EXPECT_NE(errorOf("env: {apperance: mild}\n").find("env.apperance: unknown key"),
            std::string::npos);
  EXPECT_NE(errorOf("env: {hide_camera_perturbation: maybe}\n")
                .find("env.hide_camera_perturbation: bad value"),
            std::string::npos);
}

// The local model behind refinement assumes an action's outcome depends on the action alone.
TEST(ExperimentConfig, RefinementNeedsOneStepEpisodesAndNoEarlierStageInTheReplay) {
  EXPECT_EQ(errorOf("hyperparameters: {refine_iterations: 3}\n"), "");
  EXPECT_NE(errorOf("max_tries: 5\nhyperparameters: {refine_iterations: 3}\n")
                .find("hyperparameters.refine_iterations: needs one-step episodes"),
            std::string::npos);
  const std::string staged =
      "stages: [{action_space: A2, episodes: 100}, {action_space: A3, episodes: 5000}]\n";
  EXPECT_NE(errorOf(staged + "hyperparameters: {refine_iterations: 3, buffer_size: 20000}\n")
                .find("last stage at least buffer_size"),
            std::string::npos);
  EXPECT_EQ(errorOf(staged + "hyperparameters: {refine_iterations: 3, buffer_size: 5000}\n"), "");
  EXPECT_NE(errorOf("hyperparameters: {refine_neighbours: 4}\n").find("refine_neighbours"),
            std::string::npos);
  EXPECT_NE(errorOf("hyperparameters: {refine_damping: 0}\n").find("refine_damping"),
            std::string::npos);
  EXPECT_NE(errorOf("hyperparameters: {refine_explore_fraction: 0.5}\n")
                .find("refine_iterations: > 0 needed by refine_explore_fraction"),
            std::string::npos);
  // Off unless asked for: older checkpoints evaluate as they did.
  EXPECT_FALSE(
      parseExperimentConfig("hyperparameters: {refine_iterations: 3}\n").hp.refine_restart);
  EXPECT_NE(errorOf("hyperparameters: {refine_restart: maybe}\n").find("refine_restart"),
            std::string::npos);
  const ExperimentConfig plain = parseExperimentConfig("hyperparameters: {refine_iterations: 3}\n");
  EXPECT_FALSE(plain.hp.refine_contact_free);
  EXPECT_FALSE(plain.hp.refine_anchor);
  EXPECT_NE(errorOf("hyperparameters: {refine_contact_free: 2}\n").find("refine_contact_free"),
            std::string::npos);
  EXPECT_NE(errorOf("hyperparameters: {refine_anchor: maybe}\n").find("refine_anchor"),
            std::string::npos);
  EXPECT_NE(errorOf("hyperparameters: {refine_iterations: 3, refine_explore_fraction: 2}\n")
                .find("refine_explore_fraction"),
            std::string::npos);
}

// Contact-free refinement tells free transitions by the joints each reached: the factory names
// each action dimension's joint row in the observation and the action space's map to it.
TEST(AgentFactory, ContactFreeRefinementReadsTheActiveJointsOfTheLastStage) {
  const ExperimentConfig c = parseExperimentConfig(
      "action_space: A2\nhyperparameters: {refine_iterations: 3, refine_contact_free: true}\n");
  const rl::OffPolicyConfig a = makeAgentConfig(c, {12, 3, 4, 1}, 3, 0.2);
  EXPECT_TRUE(a.refine.contact_free);
  ASSERT_EQ(a.refine.joints.size(), 4u);  // joints 1-3 and 5: observation rows 6, 7, 8, 10
  const double pi = 3.14159265358979;
  const int rows[] = {6, 7, 8, 10};
  const double offsets[] = {0, -pi / 3, 3 * pi / 8, pi / 4},
               scales[] = {pi / 2, pi / 3, 3 * pi / 8, pi / 4};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a.refine.joints[k].row, rows[k]);
    EXPECT_NEAR(a.refine.joints[k].offset, offsets[k], 1e-9) << k;
    EXPECT_NEAR(a.refine.joints[k].scale, scales[k], 1e-9) << k;
  }
  EXPECT_THROW(makeAgentConfig(c, {12, 3, 6, 1}, 3, 0.2), std::invalid_argument);  // not A2's
  EXPECT_TRUE(makeAgentConfig(parseExperimentConfig("hyperparameters: {refine_iterations: 3}\n"),
                              {12, 3, 6, 1}, 3, 0.2)
                  .refine.joints.empty());
}

TEST(ExperimentConfig, EntropyCoefficientFixedOrAuto) {
  EXPECT_FALSE(
      parseExperimentConfig("hyperparameters: {entropy_coef: auto}\n").hp.entropy_coef.has_value());
  EXPECT_DOUBLE_EQ(
      *parseExperimentConfig("hyperparameters: {entropy_coef: 0.007}\n").hp.entropy_coef, 0.007);
}

TEST(ExperimentConfig, OverridesApplyBeforeValidation) {
  const ExperimentConfig c =
      parseExperimentConfig("algorithm: sac\nhyperparameters: {batch_size: 64}\n",
                            {"hyperparameters.batch_size=128", "hyperparameters.hidden=[32, 16]",
                             "seed=9", "curriculum.floor=0.05"});
  EXPECT_EQ(c.hp.batch_size, 128);
  EXPECT_EQ(c.hp.hidden, (std::vector<int>{32, 16}));
  EXPECT_EQ(c.seed, 9u);
  EXPECT_DOUBLE_EQ(c.curriculum.floor, 0.05);
  EXPECT_NE(errorOf("algorithm: sac\n", {"hyperparameters.bogus=1"}).find("bogus"),
            std::string::npos);
  EXPECT_NE(errorOf("algorithm: sac\n", {"no_equals_sign"}).find("key=value"), std::string::npos);
}

TEST(ExperimentConfig, TotalEpisodesOverrideTargetsTheLastStage) {
  EXPECT_EQ(totalEpisodesOverride("episodes: 10\n", 40), "episodes=40");
  const std::string staged =
      "stages: [{action_space: A1, episodes: 100}, {action_space: A2, episodes: 50}]\n";
  const std::string set = totalEpisodesOverride(staged, 400);
  EXPECT_EQ(set, "stages.1.episodes=300");
  EXPECT_EQ(parseExperimentConfig(staged, {set}).totalEpisodes(), 400);
  EXPECT_THROW(totalEpisodesOverride(staged, 100), std::invalid_argument);
}

}  // namespace
}  // namespace reach::agent
