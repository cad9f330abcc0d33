// SAC with an actor that reads pixels (OffPolicyConfig::pixel_bytes): on the toy arm whose
// goal is shown as a blob in a 16x16 frame and left out of the observation, the actor, which
// sees only the frame and the arm, learns end to end through its keypoint encoder; the
// critics see the goal (asymmetric). Checkpoints keep the encoder and the replay's frames.
#include <gtest/gtest.h>

#include <filesystem>

#include "reach/rl/env.h"
#include "reach/rl/sac.h"
#include "reach/rl/td3.h"
#include "reach/rl/toy_env.h"
#include "temp_path.h"

namespace reach::rl {
namespace {

constexpr int kSide = 16;
constexpr int kBytes = kSide * kSide * 3;

// The toy arm's observation [ee xy, goal xy, q1 q2] without the goal, and a frame with the
// goal drawn as a 2x2 blob (the workspace's [-1, 1]^2 over the frame).
class ToyImageEnv final : public VecEnvWrapper {
 public:
  explicit ToyImageEnv(std::unique_ptr<VecGoalEnv> inner) : VecEnvWrapper(std::move(inner)) {
    inner_obs_.resize(inner_->spec(), numEnvs());
    inner_step_.resize(inner_->spec(), numEnvs());
  }
  EnvSpec spec() const override {
    EnvSpec s = inner_->spec();
    s.obs_dim = 4;
    s.pixel_width = s.pixel_height = kSide;
    s.pixel_bytes = kBytes;
    return s;
  }
  void reset(std::span<const std::uint8_t> mask,
             std::span<const std::optional<std::uint64_t>> seeds,
             GoalObservationBatch& out) override {
    inner_->reset(mask, seeds, inner_obs_);
    for (int i = 0; i < numEnvs(); ++i) {
      if (mask[i]) copy(i, inner_obs_, out, true);
    }
  }
  void step(const ConstMatRef<Real>& actions, StepBatch& out) override {
    inner_->step(actions, inner_step_);
    for (int i = 0; i < numEnvs(); ++i) copy(i, inner_step_.obs, out.obs, false);
    out.copyOutcomeFrom(inner_step_);
  }

 private:
  static void copy(int i, const GoalObservationBatch& in, GoalObservationBatch& out, bool draw) {
    out.observation.col(i) << in.observation(0, i), in.observation(1, i), in.observation(4, i),
        in.observation(5, i);
    out.achieved_goal.col(i) = in.achieved_goal.col(i);
    out.desired_goal.col(i) = in.desired_goal.col(i);
    if (!draw) return;
    std::uint8_t* f = out.pixels.data() + static_cast<std::size_t>(i) * kBytes;
    std::fill(f, f + kBytes, 40);
    const auto cell = [](Real v) {
      return std::clamp(static_cast<int>((v + 1) * 0.5f * (kSide - 1)), 0, kSide - 2);
    };
    const int x = cell(in.desired_goal(0, i)), y = cell(in.desired_goal(1, i));
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) f[((y + dy) * kSide + x + dx) * 3 + 2] = 250;
    }
  }
  GoalObservationBatch inner_obs_;
  StepBatch inner_step_;
};

std::unique_ptr<VecGoalEnv> makeEnv(const ToyArmConfig& cfg, int n, std::uint64_t seed) {
  std::vector<std::unique_ptr<GoalEnv>> envs;
  for (int i = 0; i < n; ++i) envs.push_back(std::make_unique<ToyArmEnv>(cfg, seed + i));
  return std::make_unique<ToyImageEnv>(std::make_unique<SerialVecEnv>(std::move(envs)));
}

OffPolicyConfig pixelConfig(const ToyArmConfig& env) {
  OffPolicyConfig c;
  c.obs_dim = 4;
  c.goal_dim = 2;
  c.action_dim = 2;
  c.hidden = {64, 64};
  c.batch_size = 64;
  c.buffer_size = 20000;
  c.learning_starts = 300;
  c.actor_lr = c.critic_lr = 1e-3;
  c.reward = env.reward;
  c.seed = 11;
  c.initial_alpha = 0.05;
  c.actor_goal_input = false;                // the actor: the arm and the frame
  c.critic_goal_input = true;                // the critics: the goal too (asymmetric)
  c.her.strategy = HerStrategy::kNeighbour;  // the toy arm starts every episode at q = 0
  c.pixel_bytes = kBytes;
  c.pixel_encoder = {kSide, kSide, 8, 8, 2};
  return c;
}

TEST(PixelActor, LearnsTheToyArmFromFramesEndToEnd) {
  ToyArmConfig env_cfg;
  env_cfg.reward = {RewardType::kDense, 0.1};
  auto env = makeEnv(env_cfg, 1, 7);
  auto eval_env = makeEnv(env_cfg, 8, 1000);
  Sac agent(pixelConfig(env_cfg));
  ASSERT_NE(agent.pixelEncoder(), nullptr);
  EXPECT_EQ(agent.actor().inputSize(), 4 + 4);  // the arm and two keypoints
  const double before = agent.evaluate(*eval_env, 200).success_rate;
  agent.learn(*env, 6000);
  const EvaluationResult after = agent.evaluate(*eval_env, 200);
  std::printf("pixel actor: success %.3f -> %.3f, mean distance %.3f m\n", before,
              after.success_rate, after.mean_distance);
  // A random policy: about 0.01; the goal is known to the actor only through the frame.
  EXPECT_LT(before, 0.2);
  EXPECT_GE(after.success_rate, 0.5);
}

// Symmetric: the critics see neither goal nor target, only the arm and the frame through
// their own encoder, trained by their loss.
TEST(PixelActor, SymmetricCriticsLearnFromFramesToo) {
  ToyArmConfig env_cfg;
  env_cfg.reward = {RewardType::kDense, 0.1};
  auto env = makeEnv(env_cfg, 1, 7);
  auto eval_env = makeEnv(env_cfg, 8, 1000);
  OffPolicyConfig c = pixelConfig(env_cfg);
  c.critic_goal_input = false;
  Sac agent(c);
  ASSERT_NE(agent.criticEncoder(), nullptr);
  agent.learn(*env, 6000);
  const EvaluationResult after = agent.evaluate(*eval_env, 200);
  std::printf("symmetric pixel agent: success %.3f, mean distance %.3f m\n", after.success_rate,
              after.mean_distance);
  EXPECT_GE(after.success_rate, 0.5);  // 0.845 on this seed
}

// One-step episodes: the episode in flight at the save starts again from its seed after the
// load, which is the one the uninterrupted run goes on with (Checkpoint.ResumedRunMatches...).
TEST(PixelActor, CheckpointWithFramesResumesExactly) {
  ToyArmConfig env_cfg;
  env_cfg.max_steps = 1;
  for (bool symmetric : {false, true}) {
    OffPolicyConfig c = pixelConfig(env_cfg);
    c.learning_starts = 100;
    c.critic_goal_input = !symmetric;
    const std::string path = nn::test::tempPath("pixel_ckpt.bin");
    auto env_a = makeEnv(env_cfg, 1, 5);
    Sac a(c);
    a.learn(*env_a, 300);
    a.save(path, /*include_replay=*/true);
    a.learn(*env_a, 300, nullptr, /*continue_episodes=*/true);

    auto env_b = makeEnv(env_cfg, 1, 5);
    Sac b(c);
    b.load(path);
    b.learn(*env_b, 300);
    EXPECT_EQ(a.parameterVector(), b.parameterVector());
    // The encoder too: the same deterministic actions on the same frames.
    auto probe = makeEnv(env_cfg, 4, 77);
    GoalObservationBatch obs;
    obs.resize(probe->spec(), 4);
    std::vector<std::uint8_t> all(4, 1);
    std::vector<std::optional<std::uint64_t>> seeds{1, 2, 3, 4};
    probe->reset(all, seeds, obs);
    MatR act_a, act_b;
    a.act(obs, true, act_a);
    b.act(obs, true, act_b);
    EXPECT_EQ(act_a, act_b);
    std::filesystem::remove(path);
  }
  const OffPolicyConfig c = pixelConfig(env_cfg);

  OffPolicyConfig bad = c;
  bad.policy_average = 0.01;
  EXPECT_THROW(Sac{bad}, std::invalid_argument);  // the average would lag the live encoder
  bad = c;
  bad.pixel_encoder.width = 8;
  EXPECT_THROW(Sac{bad}, std::invalid_argument);  // frames of another size
  EXPECT_THROW(Td3{c}, std::invalid_argument);    // its actor would ignore the frames
}

}  // namespace
}  // namespace reach::rl
