// The optional parts of the off-policy family beyond the papers: Q-filtered cloning of
// replayed actions, the learning-rate scale a schedule drives, and epsilon-random actions for
// any algorithm.
#include <gtest/gtest.h>

#include <cmath>

#include "reach/rl/hindsight_bc.h"
#include "reach/rl/sac.h"
#include "reach/rl/td3.h"
#include "reach/rl/toy_env.h"

namespace reach::rl {
namespace {

// The cloning loss (weight / b) * sum_j keep_j * ||pred_j - data_j||^2 against central
// differences, with half of the samples filtered out by the critic values.
TEST(FilteredCloning, GradientMatchesFiniteDifferences) {
  Rng rng(3);
  const int a = 3, b = 6;
  MatR pred(a, b), data(a, b), q_data(1, b), q_pol(1, b);
  for (int i = 0; i < pred.size(); ++i) pred.data()[i] = static_cast<Real>(rng.uniform(-1, 1));
  for (int i = 0; i < data.size(); ++i) data.data()[i] = static_cast<Real>(rng.uniform(-1, 1));
  for (int j = 0; j < b; ++j) {
    q_data(0, j) = static_cast<Real>(j % 2);  // odd samples: the replayed action is better
    q_pol(0, j) = Real(0.5);
  }
  const Real w = Real(0.7);
  auto loss = [&](const MatR& p) {
    double l = 0;
    for (int j = 0; j < b; ++j)
      if (q_data(0, j) > q_pol(0, j)) l += (p.col(j) - data.col(j)).squaredNorm();
    return w * l / b;
  };
  MatR grad = MatR::Zero(a, b);
  EXPECT_EQ(addFilteredCloningGrad(w, q_data, q_pol, pred, data, grad), b / 2);
  const double h = 1e-2;  // the loss is quadratic: central differences are exact up to rounding
  for (int i = 0; i < pred.size(); ++i) {
    MatR up = pred, down = pred;
    up.data()[i] += static_cast<Real>(h);
    down.data()[i] -= static_cast<Real>(h);
    EXPECT_NEAR(grad.data()[i], (loss(up) - loss(down)) / (2 * h), 1e-4) << i;
  }
  for (int j = 0; j < b; j += 2) EXPECT_EQ(grad.col(j).norm(), 0) << "filtered sample " << j;
}

std::unique_ptr<SerialVecEnv> makeEnv(int n, std::uint64_t seed) {
  ToyArmConfig cfg;
  cfg.reward = {RewardType::kSparse, 0.1};
  std::vector<std::unique_ptr<GoalEnv>> envs;
  for (int i = 0; i < n; ++i) envs.push_back(std::make_unique<ToyArmEnv>(cfg, seed + i));
  return std::make_unique<SerialVecEnv>(std::move(envs));
}

OffPolicyConfig toyConfig() {
  OffPolicyConfig c;
  c.obs_dim = 6;
  c.goal_dim = 2;
  c.action_dim = 2;
  c.hidden = {64, 64};
  c.batch_size = 64;
  c.buffer_size = 20000;
  c.learning_starts = 300;
  c.reward = {RewardType::kSparse, 0.1};
  c.her.goal_offset_in_obs = 2;
  c.seed = 11;
  c.fixed_alpha = 0.007;
  return c;
}

std::unique_ptr<OffPolicyAgent> makeAgent(bool sac, const OffPolicyConfig& c) {
  if (sac) return std::make_unique<Sac>(c);
  return std::make_unique<Td3>(c);
}

// Sparse reward, one-step episodes, HER: with cloning SAC must still solve the toy arm, and
// the term must change the run (it is really applied). The toy arm has one inverse branch,
// so cloning has nothing to gain here; its gain is on the HoLLiE arm's several branches
// (rl_client/experiments/default.yaml). Two seeds: one seed's success moves by 0.1 with the
// last bits of libm's exp on another CPU (0.815 on one machine, 0.690 on an AMD EPYC).
TEST(FilteredCloning, SacWithCloningSolvesTheSparseToyArm) {
  double success[2] = {0, 0};
  for (std::uint64_t seed : {11, 12}) {
    Vec<double> params[2];
    for (int run = 0; run < 2; ++run) {
      auto c = toyConfig();
      c.seed = seed;
      c.bc_weight = run == 0 ? 0.0 : 1.0;
      c.gradient_steps = 4;  // one update per env step
      Sac agent(c);
      auto env = makeEnv(4, 5);
      auto eval_env = makeEnv(8, 1000);
      agent.learn(*env, 6000);
      const double s = agent.evaluate(*eval_env, 200).success_rate;
      std::printf("seed %llu: success %.3f %s cloning\n", static_cast<unsigned long long>(seed), s,
                  run == 0 ? "without" : "with");
      success[run] += s / 2;
      params[run] = agent.parameterVector();
    }
    EXPECT_NE(params[0], params[1]);
  }
  EXPECT_GE(success[0], 0.75);
  EXPECT_GE(success[1], 0.7);
}

TEST(FilteredCloning, Td3RejectsItInsteadOfIgnoringIt) {
  auto c = toyConfig();
  c.bc_weight = 1.0;
  EXPECT_THROW(Td3{c}, std::invalid_argument);
  EXPECT_THROW(makeDdpg(c), std::invalid_argument);
}

TEST(LearningRateScale, ZeroFreezesEveryNetwork) {
  for (bool sac : {false, true}) {
    auto c = toyConfig();
    c.tau = 0.0;  // targets stay put, so every parameter must be frozen at lr 0
    auto agent = makeAgent(sac, c);
    auto env = makeEnv(2, 3);
    agent->learn(*env, 400);  // fills the replay and trains at full rate
    const Vec<double> before = agent->parameterVector();
    agent->setLearningRateScale(0.0);
    agent->train(20);
    EXPECT_EQ(before, agent->parameterVector()) << (sac ? "sac" : "td3");
    agent->setLearningRateScale(0.5);
    agent->train(20);
    EXPECT_NE(before, agent->parameterVector()) << (sac ? "sac" : "td3");
  }
}

TEST(RandomActions, FractionOneMakesSacExploreUniformly) {
  auto c = toyConfig();
  c.random_action_fraction = 1.0;
  Sac agent(c);
  GoalObservationBatch obs;
  obs.resize(EnvSpec{6, 2, 2, 1}, 2000);
  obs.observation.setZero();
  obs.achieved_goal.setZero();
  obs.desired_goal.setZero();
  MatR actions;
  agent.act(obs, false, actions);
  const double mean = actions.mean();
  const double var = (actions.array() - mean).square().mean();
  EXPECT_NEAR(mean, 0.0, 0.03);
  EXPECT_NEAR(var, 1.0 / 3.0, 0.02);  // uniform on [-1, 1]
  MatR modes;
  agent.act(obs, true, modes);  // noise-free actions never are random
  EXPECT_LT((modes.colwise() - modes.col(0)).norm(), 1e-5);
}

// The average only changes which network gives deterministic actions: training is the same
// run, factor 1 tracks the live actor exactly, and a checkpoint keeps the average.
TEST(PolicyAverage, ChangesDeterministicActionsOnly) {
  GoalObservationBatch obs;
  obs.resize(EnvSpec{6, 2, 2, 1}, 16);
  Rng rng(3);
  for (Eigen::Index i = 0; i < obs.observation.size(); ++i)
    obs.observation.data()[i] = rng.uniform();
  obs.achieved_goal.setZero();
  obs.desired_goal = obs.observation.middleRows(2, 2);
  for (bool sac : {false, true}) {
    MatR modes[3];
    Vec<double> live[3];
    const double factors[3] = {0.0, 1.0, 0.01};
    for (int run = 0; run < 3; ++run) {
      auto c = toyConfig();
      c.policy_average = factors[run];
      auto agent = makeAgent(sac, c);
      auto env = makeEnv(2, 3);
      agent->learn(*env, 500);
      agent->act(obs, true, modes[run]);
      const Vec<double> p = agent->parameterVector();  // the average's come last
      live[run] = run == 0 ? p : Vec<double>(p.head(live[0].size()));
      if (run == 2) {
        const std::string path = ::testing::TempDir() + "/policy_average.ckpt";
        agent->save(path);
        auto loaded = makeAgent(sac, c);
        loaded->load(path);
        MatR again;
        loaded->act(obs, true, again);
        EXPECT_EQ(again, modes[2]) << "the checkpoint restores the average";
      }
    }
    const char* name = sac ? "sac" : "td3";
    EXPECT_EQ(modes[0], modes[1]) << name << ": factor 1 is the live actor";
    EXPECT_GT((modes[2] - modes[0]).norm(), 1e-3) << name << ": factor 0.01 lags it";
    EXPECT_EQ(live[0], live[2]) << name << ": the live networks train the same";
  }
}

// Tolerance relabelling (rl/her.h): the critics get the threshold as one more input and SAC
// still solves the sparse toy arm with it.
TEST(ToleranceRelabelling, CriticsSeeTheThresholdAndSacStillSolvesTheToyArm) {
  auto c = toyConfig();
  c.gradient_steps = 4;
  Sac plain(c);
  c.her.tolerance_fraction = 0.5;
  Sac agent(c);
  // Two critics and their targets, each with one weight more per first-layer unit.
  EXPECT_EQ(agent.parameterVector().size() - plain.parameterVector().size(), 4 * c.hidden[0]);
  auto env = makeEnv(4, 5);
  auto eval_env = makeEnv(8, 1000);
  agent.learn(*env, 6000);
  const double success = agent.evaluate(*eval_env, 200).success_rate;
  std::printf("sparse toy arm with tolerance relabelling: success %.3f\n", success);
  EXPECT_GE(success, 0.75);
}

// Mean final distance of one wave of deterministic one-step episodes on env.
double meanDeterministicDistance(OffPolicyAgent& agent, VecGoalEnv& env, bool refined) {
  const EnvSpec spec = env.spec();
  const int n = env.numEnvs();
  GoalObservationBatch obs;
  obs.resize(spec, n);
  StepBatch step;
  step.resize(spec, n);
  std::vector<std::uint8_t> all(n, 1);
  std::vector<std::optional<std::uint64_t>> seeds(n);
  for (int i = 0; i < n; ++i) seeds[i] = 500 + i;
  env.reset(all, seeds, obs);
  MatR actions(spec.action_dim, n);
  agent.act(obs, true, actions);
  if (refined) agent.refineActions(obs, actions);
  env.step(actions, step);
  return step.distance.cast<double>().mean();
}

// Sparse reward at 0.1 m says nothing inside 0.1 m; refined on the replay's local model, the
// same policy's actions miss by far less. Refinement is off by default and never touches
// training: the run is bit-identical with and without it.
TEST(Refinement, SacOnTheToyArmMissesFarLessWithRefinedActions) {
  auto c = toyConfig();
  c.gradient_steps = 4;
  Sac plain(c);
  c.refine.iterations = 3;
  c.refine.neighbours = 16;
  Sac agent(c);
  auto env = makeEnv(4, 5), env2 = makeEnv(4, 5);
  plain.learn(*env2, 6000);
  agent.learn(*env, 6000);
  EXPECT_EQ(plain.parameterVector(), agent.parameterVector());
  auto eval_env = makeEnv(200, 1000);
  const double raw = meanDeterministicDistance(agent, *eval_env, false);
  const double refined = meanDeterministicDistance(agent, *eval_env, true);
  EXPECT_EQ(meanDeterministicDistance(plain, *eval_env, true), raw);  // off: no-op
  std::printf("sparse toy arm: mean distance %.4f m, refined %.4f m\n", raw, refined);
  EXPECT_LT(refined, raw / 2);  // measured: 0.0409 -> 0.0140 m
}

// Collects the final distance of every training episode.
struct DistanceLog : TrainingCallback {
  std::vector<double> distances;
  void onEpisodeEnd(OffPolicyAgent&, const EpisodeSummary& e) override {
    distances.push_back(e.final_distance);
  }
};

// Refined exploration: exploration actions become the refined deterministic action (plus
// noise, here none), so the replay gathers outcomes near the solutions: late in training its
// episodes must land far closer to their goals than SAC's own exploration does. (On the toy arm
// the final policy does not gain from it: 2000 random 2-D actions are already dense and SAC
// loses half its exploration, 0.0245 vs 0.0302 m refined at fraction 0.5. Its gain is on the
// 6-joint arm: rl_client/experiments/default.yaml.)
TEST(Refinement, RefinedExplorationActsWithRefinedActions) {
  double late[2] = {0, 0};
  for (int run = 0; run < 2; ++run) {
    auto c = toyConfig();
    c.gradient_steps = 4;
    c.learning_starts = 2000;
    c.refine.iterations = 3;
    c.refine.neighbours = 16;
    c.refine.explore_fraction = run == 0 ? 0.0 : 1.0;
    c.refine.explore_noise = 0.0;
    Sac agent(c);
    auto env = makeEnv(4, 5);
    DistanceLog log;
    agent.learn(*env, 6000, &log);
    ASSERT_EQ(log.distances.size(), 6000u);
    for (int e = 5000; e < 6000; ++e) late[run] += log.distances[e] / 1000;
  }
  std::printf(
      "last 1000 training episodes: mean distance %.4f m (SAC exploration), %.4f m "
      "(refined exploration)\n",
      late[0], late[1]);
  EXPECT_LT(late[1], late[0] / 2);
}

}  // namespace
}  // namespace reach::rl
