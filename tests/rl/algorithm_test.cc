// TD3, DDPG and SAC on the toy arm with fixed seeds: they must solve it, and runs must be
// reproducible and resumable.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "archive_file_checks.h"
#include "reach/rl/env.h"
#include "reach/rl/sac.h"
#include "reach/rl/td3.h"
#include "reach/rl/toy_env.h"
#include "temp_path.h"

namespace reach::rl {
namespace {

std::unique_ptr<SerialVecEnv> makeEnv(const ToyArmConfig& cfg, int n, std::uint64_t seed) {
  std::vector<std::unique_ptr<GoalEnv>> envs;
  for (int i = 0; i < n; ++i) envs.push_back(std::make_unique<ToyArmEnv>(cfg, seed + i));
  return std::make_unique<SerialVecEnv>(std::move(envs));
}

OffPolicyConfig toyConfig(const ToyArmConfig& env) {
  OffPolicyConfig c;
  c.obs_dim = 6;
  c.goal_dim = 2;
  c.action_dim = 2;
  c.hidden = {64, 64};
  c.batch_size = 128;
  c.buffer_size = 20000;
  c.learning_starts = 300;
  c.actor_lr = 1e-3;
  c.critic_lr = 1e-3;
  c.reward = env.reward;
  c.her.goal_offset_in_obs = 2;
  c.seed = 42;
  // Rewards here are O(1): an entropy coefficient starting at 1 would drown them.
  c.initial_alpha = 0.05;
  return c;
}

enum class Algo { kTd3, kDdpg, kSac };

std::unique_ptr<OffPolicyAgent> makeAgent(Algo algo, const OffPolicyConfig& c) {
  switch (algo) {
    case Algo::kTd3:
      return std::make_unique<Td3>(c);
    case Algo::kDdpg:
      return makeDdpg(c);
    case Algo::kSac:
      return std::make_unique<Sac>(c);
  }
  return nullptr;
}

struct SolveCase {
  Algo algo;
  const char* name;
  int steps;
  double min_success;  // at the env threshold, noise-free, 200 episodes
};

class SolvesOneStepToyArm : public ::testing::TestWithParam<SolveCase> {};

TEST_P(SolvesOneStepToyArm, ReachesStatedSuccessRate) {
  ToyArmConfig env_cfg;
  env_cfg.reward = {RewardType::kDense, 0.1};
  auto env = makeEnv(env_cfg, 1, 7);
  auto eval_env = makeEnv(env_cfg, 8, 1000);
  auto agent = makeAgent(GetParam().algo, toyConfig(env_cfg));
  const double before = agent->evaluate(*eval_env, 200).success_rate;
  agent->learn(*env, GetParam().steps);
  const EvaluationResult after = agent->evaluate(*eval_env, 200);
  std::printf("%s: success %.3f -> %.3f, mean distance %.3f m\n", GetParam().name, before,
              after.success_rate, after.mean_distance);
  EXPECT_GE(after.success_rate, GetParam().min_success);
  EXPECT_LT(before, 0.3);
}

// Over seeds 40-47 these settings gave 0.63-0.96 success after 6000 steps (mean 0.87) on
// both SIMD paths, so one fixed seed is asserted with margin, not at its lucky value; the
// random policy scores about 0.01.
INSTANTIATE_TEST_SUITE_P(All, SolvesOneStepToyArm,
                         ::testing::Values(SolveCase{Algo::kTd3, "td3", 6000, 0.75},
                                           SolveCase{Algo::kDdpg, "ddpg", 6000, 0.75},
                                           SolveCase{Algo::kSac, "sac", 6000, 0.75}),
                         [](const auto& info) { return std::string(info.param.name); });

// An actor without the goal input (asymmetric: only the critics see it). The toy arm's
// observation carries the target itself, so such an actor can still solve it; with HER it
// learns only from the samples whose goal was not relabelled.
TEST(AsymmetricActor, SeesTheObservationAloneAndStillLearns) {
  ToyArmConfig env_cfg;
  env_cfg.reward = {RewardType::kDense, 0.1};
  auto env = makeEnv(env_cfg, 1, 7);
  auto eval_env = makeEnv(env_cfg, 8, 1000);
  OffPolicyConfig c = toyConfig(env_cfg);
  c.actor_goal_input = false;
  Sac agent(c);
  EXPECT_EQ(agent.actor().inputSize(), c.obs_dim);
  agent.learn(*env, 6000);
  // 0.725 on this seed (the symmetric agents: 0.63-0.96 over seeds; a random policy 0.01),
  // from a fifth of each batch.
  EXPECT_GE(agent.evaluate(*eval_env, 200).success_rate, 0.5);

  OffPolicyConfig bad = toyConfig(env_cfg);
  bad.critic_goal_input = false;
  EXPECT_THROW(Sac{bad}, std::invalid_argument);  // an actor that sees more than its critics
  bad.actor_goal_input = false;
  EXPECT_THROW(Sac{bad}, std::invalid_argument);  // HER for a goal no network sees
  bad.her.strategy = HerStrategy::kNone;
  EXPECT_NO_THROW(Sac{bad});
  bad.refine.iterations = 3;
  EXPECT_THROW(Sac{bad}, std::invalid_argument);  // refinement aims at an unseen goal
}

TEST(Determinism, SameSeedGivesIdenticalParameters) {
  for (Algo algo : {Algo::kTd3, Algo::kSac}) {
    ToyArmConfig env_cfg;
    env_cfg.one_step = false;
    Vec<double> p[2];
    for (auto& params : p) {
      auto env = makeEnv(env_cfg, 2, 3);
      auto c = toyConfig(env_cfg);
      c.learning_starts = 100;
      auto agent = makeAgent(algo, c);
      agent->learn(*env, 400);
      params = agent->parameterVector();
    }
    EXPECT_EQ(p[0], p[1]);
    auto env = makeEnv(env_cfg, 2, 3);
    auto c = toyConfig(env_cfg);
    c.seed = 43;
    auto other = makeAgent(algo, c);
    other->learn(*env, 400);
    EXPECT_NE(p[0], other->parameterVector());
  }
}

// Training while the env steps must not make a run depend on thread timing, and must still
// learn (the round sees the replay one vector step old).
TEST(OverlappedCollection, IsDeterministicAndStillLearns) {
  ToyArmConfig env_cfg;
  env_cfg.reward = {RewardType::kDense, 0.1};
  Vec<double> p[2];
  double success[2] = {0, 0};
  for (int run = 0; run < 2; ++run) {
    auto env = makeEnv(env_cfg, 4, 7);
    auto eval_env = makeEnv(env_cfg, 8, 1000);
    auto c = toyConfig(env_cfg);
    c.overlap_collection = true;
    c.gradient_steps = 4;  // one update per env step, as the sequential test
    auto agent = makeAgent(Algo::kSac, c);
    agent->learn(*env, 6000);
    p[run] = agent->parameterVector();
    success[run] = agent->evaluate(*eval_env, 200).success_rate;
  }
  EXPECT_EQ(p[0], p[1]);
  EXPECT_EQ(success[0], success[1]);
  EXPECT_GE(success[0], 0.75);
}

// A second thread (the twin critics' passes, the refinements) changes nothing: the same
// parameters as on one thread, with the env step overlapped (the critics' worker then sits out
// while a step is in flight) and not.
TEST(SecondThread, GivesTheRunOfOneThread) {
  for (Algo algo : {Algo::kTd3, Algo::kSac}) {
    for (bool overlap : {false, true}) {
      Vec<double> p[2];
      for (int parallel = 0; parallel < 2; ++parallel) {
        ToyArmConfig env_cfg;
        env_cfg.max_steps = 1;
        auto env = makeEnv(env_cfg, 4, 11);
        auto c = toyConfig(env_cfg);
        c.overlap_collection = overlap;
        c.learning_starts = 100;
        c.gradient_steps = 8;
        c.refine.iterations = 3;
        c.refine.neighbours = 16;
        c.refine.explore_fraction = 0.5;
        auto agent = makeAgent(algo, c);
        agent->setSecondThread(parallel == 1);
        agent->learn(*env, 1200);
        p[parallel] = agent->parameterVector();
      }
      EXPECT_EQ(p[0], p[1]) << (algo == Algo::kSac ? "SAC" : "TD3") << " overlap " << overlap;
      EXPECT_GT(p[0].size(), 0);
    }
  }
}

// A VecGoalEnv whose step throws after a few calls, as a lost server does past its retries.
class FailingVecEnv final : public VecEnvWrapper {
 public:
  using VecEnvWrapper::VecEnvWrapper;
  void step(const ConstMatRef<Real>& actions, StepBatch& out) override {
    if (++steps_ > 20) throw std::runtime_error("server gone");
    VecEnvWrapper::step(actions, out);
  }

 private:
  int steps_ = 0;
};

TEST(OverlappedCollection, StepErrorsReachTheCaller) {
  ToyArmConfig env_cfg;
  FailingVecEnv env(makeEnv(env_cfg, 2, 3));
  auto c = toyConfig(env_cfg);
  c.overlap_collection = true;
  c.learning_starts = 10;
  auto agent = makeAgent(Algo::kTd3, c);
  EXPECT_THROW(agent->learn(env, 1000), std::runtime_error);
  EXPECT_EQ(agent->envSteps(), 40);
}

// One-step episodes, as Reach's: the episode in flight at the save starts again from its seed
// after the load, which is the episode the uninterrupted run goes on with. (An episode of
// several steps would start again from its first step.)
TEST(Checkpoint, ResumedRunMatchesUninterruptedRun) {
  for (Algo algo : {Algo::kTd3, Algo::kDdpg, Algo::kSac}) {
    ToyArmConfig env_cfg;
    env_cfg.max_steps = 1;
    auto c = toyConfig(env_cfg);
    c.learning_starts = 100;
    const std::string path = nn::test::tempPath("ckpt.bin");
    auto env_a = makeEnv(env_cfg, 1, 5);
    auto a = makeAgent(algo, c);
    a->learn(*env_a, 300);
    a->save(path, /*include_replay=*/true);
    a->learn(*env_a, 300, nullptr, /*continue_episodes=*/true);

    auto env_b = makeEnv(env_cfg, 1, 5);
    auto b = makeAgent(algo, c);
    b->load(path);
    EXPECT_EQ(b->envSteps(), 300);
    b->learn(*env_b, 300);
    EXPECT_EQ(a->updates(), b->updates());
    EXPECT_EQ(a->parameterVector(), b->parameterVector());
    std::filesystem::remove(path);
  }
}

TEST(Checkpoint, WrongAlgorithmIsRejected) {
  ToyArmConfig env_cfg;
  auto c = toyConfig(env_cfg);
  const std::string path = nn::test::tempPath("td3.bin");
  Td3(c).save(path);
  Sac sac(c);
  EXPECT_THROW(sac.load(path), std::runtime_error);
  std::filesystem::remove(path);
}

// A flipped bit, a truncation, an empty or a foreign file: refused, naming the file, never loaded.
TEST(Checkpoint, AgentFilesThatLieAreRefused) {
  ToyArmConfig env_cfg;
  auto c = toyConfig(env_cfg);
  const std::string path = nn::test::tempPath("lies.bin");
  Td3(c).save(path);
  Td3 agent(c);
  agent.load(path);
  // A version-1 file (written before agent files had a checksum and kept the collection's
  // state: the same bytes without the trailer and, for an agent that never collected, the 8 + 4
  // bytes before the replay flag) still loads.
  std::string bytes = nn::loadBytes(path);
  const std::size_t version_at = 4 + std::string("reach-rl-checkpoint").size();
  const std::uint32_t one = 1;
  std::memcpy(bytes.data() + version_at, &one, sizeof one);
  bytes.resize(bytes.size() - 8);
  bytes.erase(bytes.size() - 1 - 12, 12);
  nn::saveBytes(path, bytes);
  EXPECT_NO_THROW(agent.load(path));
  Td3(c).save(path);
  test::expectFilesThatLieRefused(path, "lies.bin", "agent file",
                                  [&](const std::string& p) { agent.load(p); });
  std::filesystem::remove(path);
}

TEST(MultiStep, Td3WithHerLearnsToReachWithinTheStepLimit) {
  ToyArmConfig env_cfg;
  env_cfg.one_step = false;
  env_cfg.max_steps = 10;
  env_cfg.reward = {RewardType::kSparse, 0.1};
  auto env = makeEnv(env_cfg, 1, 9);
  auto eval_env = makeEnv(env_cfg, 8, 2000);
  auto c = toyConfig(env_cfg);
  c.her.terminate_on_success = true;
  c.gamma = 0.9;
  Td3 agent(c);
  const double before = agent.evaluate(*eval_env, 100).success_rate;
  agent.learn(*env, 10000);
  const double after = agent.evaluate(*eval_env, 100).success_rate;
  std::printf("td3+her multi-step: success %.3f -> %.3f\n", before, after);
  EXPECT_GE(after, 0.45);  // measured 0.55 with this seed, from 0.0
}

}  // namespace
}  // namespace reach::rl
