#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <thread>

#include "env_test_support.h"
#include "reach/agent/grpc_vec_env.h"
#include "reach/common/child_process.h"
#include "reach/common/rng.h"

namespace reach::agent {
namespace {

using namespace std::chrono_literals;
using namespace reach::agent::test;

// One server shared by the suites that do not kill it.
class EnvTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = std::make_unique<LocalReachServer>(startServer()); }
  static void TearDownTestSuite() { server_.reset(); }

  static GrpcEnvConfig config(int n, const std::string& space = "A3") {
    GrpcEnvConfig c;
    c.servers = {server_->address};
    c.num_envs = n;
    c.action_space = space;
    c.seed = 7;
    c.reward = {rl::RewardType::kDense, 0.1};
    c.deadlines.call = 60s;
    c.deadlines.create = 60s;
    return c;
  }

  static std::unique_ptr<LocalReachServer> server_;
};
std::unique_ptr<LocalReachServer> EnvTest::server_;

TEST_F(EnvTest, SpecDimsPerActionSpace) {
  for (const auto& [name, dims] :
       std::vector<std::pair<std::string, int>>{{"A1", 3}, {"A2", 4}, {"A3", 6}}) {
    GrpcVecEnv env(config(1, name));
    EXPECT_EQ(env.spec().action_dim, dims) << name;
    EXPECT_EQ(env.spec().obs_dim, 12);
    EXPECT_EQ(env.spec().goal_dim, 3);
    EXPECT_EQ(env.numEnvs(), 1);
  }
  auto bad = config(1, "A9");
  EXPECT_THROW(GrpcVecEnv{bad}, std::invalid_argument);
}

TEST_F(EnvTest, OneStepEpisodesShapesAndValues) {
  GrpcVecEnv env(config(4));
  Buffers b(env);
  env.reset(b.all, b.seeds, b.obs);
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(b.obs.achieved_goal(k, i), b.obs.observation(k, i));
      EXPECT_EQ(b.obs.desired_goal(k, i), b.obs.observation(3 + k, i));
      EXPECT_NEAR(b.obs.desired_goal(k, i), env.episodeTargets()[i][k], 1e-5);
    }
    EXPECT_NEAR(b.obs.desired_goal(2, i), 1.12, 0.01);  // the cylinder stands on the table
    for (int q = 6; q < 12; ++q) EXPECT_NEAR(b.obs.observation(q, i), 0.0, 1e-3);  // at rest
  }
  Rng rng(3);
  b.randomActions(rng);
  env.step(b.actions, b.step);
  const rl::RewardFunction reward = env.rewardFunction();
  for (int i = 0; i < 4; ++i) {
    const double d = b.step.distance(i);
    EXPECT_NEAR(d, goalDistance(b.step.obs, i), 1e-5);
    EXPECT_GT(d, 0.0);
    EXPECT_FLOAT_EQ(b.step.reward(i), static_cast<float>(reward(d)));
    EXPECT_EQ(b.step.success[i], d < reward.threshold);
    EXPECT_EQ(b.step.terminated[i], 1);  // one-step episodes always end
    EXPECT_EQ(b.step.truncated[i], 0);
    EXPECT_EQ(env.dropped()[i], 0);
    // The arm moved away from rest.
    EXPECT_GT((b.step.obs.observation.col(i).segment(6, 6) - b.obs.observation.col(i).segment(6, 6))
                  .norm(),
              0.05);
  }
  EXPECT_EQ(env.stats().round_trips, 2u);  // one reset and one step call
}

TEST_F(EnvTest, ZeroWidthJointsStayFixed) {
  GrpcVecEnv env(config(2, "A1"));
  Buffers b(env);
  env.reset(b.all, b.seeds, b.obs);
  // Upper arm upright, forearm horizontal: clear of the table (an arm that hits the table at
  // speed can bend the held wrist joints; that is contact physics, not the action mapping).
  b.actions.setConstant(0.0f);
  b.actions.row(1).setConstant(1.0f);  // q2 = 0
  env.step(b.actions, b.step);
  // A1 holds joints 4-6 at 0 while joints 1-3 follow the action; joint 5 carries the hand's
  // weight here.
  for (int q : {3, 4, 5}) {
    EXPECT_NEAR(b.step.obs.observation(6 + q, 0), 0.0, 0.002)
        << "joint " << q + 1 << ": " << b.step.obs.observation.col(0).transpose();
  }
  EXPECT_GT(std::abs(b.step.obs.observation(8, 0)), 0.3);  // q3 at mid range
}

// The server's contact flag reaches the batch: the rest pose (arm straight up) touches nothing;
// every joint at mid range folds the arm onto the table.
TEST_F(EnvTest, StepsTellWhetherTheArmEndedOnTheTable) {
  GrpcVecEnv env(config(2));
  Buffers b(env);
  env.reset(b.all, b.seeds, b.obs);
  b.actions.setZero();
  b.actions.col(0) << 0.0f, 1.0f, -1.0f, 0.0f, -1.0f, 0.0f;  // q = 0: the rest pose
  env.step(b.actions, b.step);
  EXPECT_EQ(b.step.touched[0], 0);
  EXPECT_EQ(b.step.touched[1], 1);
  EXPECT_LT(b.step.obs.achieved_goal(2, 1), 1.15);  // the hand came down to the table
}

TEST_F(EnvTest, MultiTryEpisodesTruncateOrTerminate) {
  auto c = config(2);
  c.max_tries = 3;
  c.reward = {rl::RewardType::kSparse, 1e-4};  // unreachable: every episode runs out of tries
  GrpcVecEnv env(c);
  EXPECT_EQ(env.spec().max_episode_steps, 3);
  Buffers b(env);
  env.reset(b.all, b.seeds, b.obs);
  Rng rng(5);
  for (int t = 1; t <= 3; ++t) {
    b.randomActions(rng);
    env.step(b.actions, b.step);
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(b.step.terminated[i], 0) << t;
      EXPECT_EQ(b.step.truncated[i], t == 3 ? 1 : 0) << t;
      EXPECT_EQ(b.step.reward(i), 0.0f);
    }
  }
  // The last try also reset the sessions: this reset needs no call.
  EXPECT_EQ(env.stats().round_trips, 4u);
  // A threshold every pose meets: success ends the episode on its first try.
  env.setRewardFunction({rl::RewardType::kSparse, 10.0});
  env.reset(b.all, b.seeds, b.obs);
  EXPECT_EQ(env.stats().round_trips, 4u);
  EXPECT_EQ(env.stats().folded_resets, 2u);
  EXPECT_EQ(b.obs.observation.middleRows(6, 6).norm(), 0.0f);  // a fresh episode: q = 0
  b.randomActions(rng);
  env.step(b.actions, b.step);
  // An early end was not known in advance: the next reset is a call of its own.
  env.reset(b.all, b.seeds, b.obs);
  EXPECT_EQ(env.stats().round_trips, 6u);
  EXPECT_EQ(env.stats().folded_resets, 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(b.step.terminated[i], 1);
    EXPECT_EQ(b.step.truncated[i], 0);
    EXPECT_EQ(b.step.success[i], 1);
    EXPECT_EQ(b.step.reward(i), 1.0f);
  }
}

// Two envs from the same config see the same episodes; another seed sees others.
TEST_F(EnvTest, SameSeedSameObservations) {
  auto run = [&](std::uint64_t seed) {
    auto c = config(3);
    c.seed = seed;
    GrpcVecEnv env(c);
    Buffers b(env);
    Rng rng(11);
    std::vector<rl::MatR> seen;
    for (int e = 0; e < 2; ++e) {
      env.reset(b.all, b.seeds, b.obs);
      seen.push_back(b.obs.observation);
      b.randomActions(rng);
      env.step(b.actions, b.step);
      seen.push_back(b.step.obs.observation);
    }
    return seen;
  };
  const auto a = run(21), b = run(21), c = run(22);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k], b[k]) << k;
  EXPECT_GT((a[0].middleRows(3, 2) - c[0].middleRows(3, 2)).norm(), 1e-3);
}

TEST_F(EnvTest, SeededResetsFixTargetsAcrossConfigs) {
  auto c1 = config(2);
  auto c2 = config(2);
  c2.seed = 999;
  GrpcVecEnv e1(c1), e2(c2);
  Buffers b1(e1), b2(e2);
  b1.seeds = {101, 202};
  b2.seeds = {101, 202};
  e1.reset(b1.all, b1.seeds, b1.obs);
  e2.reset(b2.all, b2.seeds, b2.obs);
  EXPECT_EQ(b1.obs.desired_goal, b2.obs.desired_goal);
  EXPECT_NE(b1.obs.desired_goal.col(0), b1.obs.desired_goal.col(1));
}

// Pixels whose colours differ by more than 30 (sum over R, G, B) between two frames.
double changedFraction(const vision::Frame& a, const vision::Frame& b) {
  EXPECT_EQ(a.rgb.size(), b.rgb.size());
  int changed = 0;
  for (std::size_t p = 0; p + 2 < a.rgb.size(); p += 3) {
    int d = 0;
    for (int k = 0; k < 3; ++k) d += std::abs(int(a.rgb[p + k]) - int(b.rgb[p + k]));
    changed += d > 30;
  }
  return static_cast<double>(changed) / static_cast<double>(a.rgb.size() / 3);
}

// The env's appearance reaches its sessions: the same targets, other frames; each episode's
// background is its own frame without the target (same clutter and light).
TEST_F(EnvTest, AppearanceReachesTheSessionsAndBackgroundsMatchTheirEpisode) {
  auto c = config(2);
  c.frames = true;
  c.fold_resets = false;
  c.episode_backgrounds = true;
  auto c_strong = c;
  c_strong.appearance.preset = "strong";
  GrpcVecEnv none(c), strong(c_strong);
  Buffers bn(none), bs(strong);
  for (int e = 0; e < 3; ++e) {
    bn.seeds = {std::uint64_t(300 + e), std::uint64_t(400 + e)};
    bs.seeds = bn.seeds;
    none.reset(bn.all, bn.seeds, bn.obs);
    strong.reset(bs.all, bs.seeds, bs.obs);
    EXPECT_EQ(bn.obs.observation, bs.obs.observation) << e;
    for (int i = 0; i < 2; ++i) {
      EXPECT_GT(changedFraction(none.frame(i), strong.frame(i)), 0.05) << e << " " << i;
      EXPECT_LT(changedFraction(strong.episodeBackground(i), strong.frame(i)), 0.05) << e;
      EXPECT_GT(changedFraction(strong.episodeBackground(i), strong.frame(i)), 0.0) << e;
    }
  }
  // Without an appearance the scene is static: every episode's background is the one of
  // start-up, bit for bit.
  EXPECT_EQ(none.episodeBackground(0).rgb, none.backgroundFrame().rgb);
  auto bad = c;
  bad.appearance.preset = "harsh";
  EXPECT_THROW(GrpcVecEnv{bad}, std::invalid_argument);
  auto folded = c;
  folded.fold_resets = true;
  EXPECT_THROW(GrpcVecEnv{folded}, std::invalid_argument);
}

TEST_F(EnvTest, ExplicitTargetsAreUsedInOrder) {
  GrpcVecEnv env(config(2));
  Buffers b(env);
  env.setTargets({{0.30, -0.20, 0.0}, {-0.25, 0.05, 0.0}, {0.40, 0.10, 0.0}});
  env.reset(b.all, b.seeds, b.obs);
  EXPECT_NEAR(b.obs.desired_goal(0, 0), 0.30, 1e-6);
  EXPECT_NEAR(b.obs.desired_goal(1, 0), -0.20, 1e-6);
  EXPECT_NEAR(b.obs.desired_goal(0, 1), -0.25, 1e-6);
  EXPECT_NEAR(b.obs.desired_goal(1, 1), 0.05, 1e-6);
  EXPECT_NEAR(env.episodeTargets()[1][0], -0.25, 1e-6);
  EXPECT_EQ(env.pendingTargets(), 1u);
  b.actions.setZero();
  env.step(b.actions, b.step);
  // Only env 1 resets: it takes the third target.
  std::vector<std::uint8_t> mask{0, 1};
  env.reset(mask, b.seeds, b.obs);
  EXPECT_NEAR(b.obs.desired_goal(0, 1), 0.40, 1e-6);
  EXPECT_NEAR(b.obs.desired_goal(1, 1), 0.10, 1e-6);
  EXPECT_EQ(env.pendingTargets(), 0u);
}

// A one-step episode's execute also resets for the next (reset_after); the episodes must
// be the same as with a round trip per reset, at half the calls.
TEST_F(EnvTest, FoldedResetsMatchRoundTripResets) {
  auto c = config(4);
  auto c_fold = c;
  c.fold_resets = false;
  GrpcVecEnv plain(c), folded(c_fold);
  Buffers bp(plain), bf(folded);
  Rng rng(17);
  constexpr int kEpisodes = 20;
  double t_plain = 0, t_fold = 0;
  for (int e = 0; e < kEpisodes; ++e) {
    bp.randomActions(rng);
    bf.actions = bp.actions;
    auto t0 = std::chrono::steady_clock::now();
    plain.reset(bp.all, bp.seeds, bp.obs);
    plain.step(bp.actions, bp.step);
    auto t1 = std::chrono::steady_clock::now();
    folded.reset(bf.all, bf.seeds, bf.obs);
    folded.step(bf.actions, bf.step);
    auto t2 = std::chrono::steady_clock::now();
    if (e > 0) {  // the first episode always needs a real reset
      t_plain += std::chrono::duration<double, std::milli>(t1 - t0).count();
      t_fold += std::chrono::duration<double, std::milli>(t2 - t1).count();
    }
    ASSERT_EQ(bp.obs.observation, bf.obs.observation) << e;
    ASSERT_EQ(bp.step.obs.observation, bf.step.obs.observation) << e;
    ASSERT_EQ(bp.step.distance, bf.step.distance) << e;
  }
  EXPECT_EQ(plain.stats().round_trips, 2u * kEpisodes);
  EXPECT_EQ(folded.stats().round_trips, kEpisodes + 1u);
  EXPECT_EQ(folded.stats().folded_resets, 4u * (kEpisodes - 1));
  std::cout << "[ round trips ] 4 envs, " << kEpisodes
            << " one-step episodes each: " << plain.stats().round_trips << " unfolded ("
            << static_cast<double>(plain.stats().round_trips) / kEpisodes
            << " per vector episode), " << folded.stats().round_trips << " folded ("
            << static_cast<double>(folded.stats().round_trips) / kEpisodes << ")\n";
  std::cout << "[ timing ] 4 envs, one-step episodes: " << t_plain / (kEpisodes - 1)
            << " ms/episode with a reset round trip, " << t_fold / (kEpisodes - 1)
            << " ms/episode folded\n";
}

TEST(EnvServersTest, TwoServersSpreadSessions) {
  auto s0 = startServer();
  auto s1 = startServer();
  GrpcEnvConfig c;
  c.servers = {s0.address, s1.address};
  c.num_envs = 5;
  c.seed = 3;
  GrpcVecEnv env(c);
  const std::vector<int> expected{0, 1, 0, 1, 0};
  EXPECT_EQ(std::vector<int>(env.envServers().begin(), env.envServers().end()), expected);
  Buffers b(env);
  env.reset(b.all, b.seeds, b.obs);
  Rng rng(1);
  b.randomActions(rng);
  env.step(b.actions, b.step);
  EXPECT_EQ(env.stats().round_trips, 4u);  // one call per server for reset and for step
  EXPECT_EQ(env.stats().sessions_created, 5u);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(b.step.distance(i), goalDistance(b.step.obs, i), 1e-5);
}

// kill -9 mid-run, a new server on the same port: stepping goes on, the in-flight episodes
// count as dropped.
TEST(EnvReconnectTest, ServerRestartOnSamePort) {
  auto server = startServer();
  auto c = fastRecovery({server.address}, 3);
  std::vector<std::string> events;
  c.log = [&](const std::string& m) { events.push_back(m); };
  GrpcVecEnv env(c);
  Buffers b(env);
  Rng rng(9);
  env.reset(b.all, b.seeds, b.obs);
  b.randomActions(rng);
  env.step(b.actions, b.step);
  env.reset(b.all, b.seeds, b.obs);

  server.process->kill();
  std::unique_ptr<LocalReachServer> restarted;
  std::thread restart([&] {
    std::this_thread::sleep_for(200ms);
    restarted = std::make_unique<LocalReachServer>(
        startServer({"--listen", "127.0.0.1:" + std::to_string(server.port)}));
  });
  b.randomActions(rng);
  try {
    env.step(b.actions, b.step);  // blocks in the recovery until the new server answers
  } catch (const std::exception& e) {
    restart.join();
    FAIL() << e.what();
  }
  restart.join();
  ASSERT_TRUE(restarted);
  EXPECT_EQ(env.stats().reconnects, 1u);
  EXPECT_EQ(env.stats().dropped_episodes, 3u);
  EXPECT_FALSE(events.empty());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(env.dropped()[i], 1);
    EXPECT_EQ(b.step.dropped[i], 1);
    EXPECT_EQ(b.step.truncated[i], 1);
    EXPECT_EQ(b.step.terminated[i], 0);
  }
  // The caller resets the dropped envs and carries on.
  env.reset(b.all, b.seeds, b.obs);
  b.randomActions(rng);
  env.step(b.actions, b.step);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(env.dropped()[i], 0);
    EXPECT_EQ(b.step.dropped[i], 0);
    EXPECT_EQ(b.step.terminated[i], 1);
    EXPECT_NEAR(b.step.distance(i), goalDistance(b.step.obs, i), 1e-5);
  }
  EXPECT_EQ(env.stats().dropped_episodes, 3u);
}

// One of two servers dies for good: its sessions move to the other after failover_after,
// and only its in-flight episodes are dropped.
TEST(EnvReconnectTest, FailoverToRemainingServer) {
  auto s0 = startServer();
  auto s1 = startServer();
  auto c = fastRecovery({s0.address, s1.address}, 4);
  c.max_tries = 3;
  c.reward = {rl::RewardType::kSparse, 1e-4};
  GrpcVecEnv env(c);
  Buffers b(env);
  Rng rng(2);
  env.reset(b.all, b.seeds, b.obs);
  b.randomActions(rng);
  env.step(b.actions, b.step);  // episodes now in flight everywhere
  s1.process->kill();
  b.randomActions(rng);
  env.step(b.actions, b.step);
  EXPECT_EQ(env.stats().failovers, 1u);
  const std::vector<int> expected{0, 0, 0, 0};
  EXPECT_EQ(std::vector<int>(env.envServers().begin(), env.envServers().end()), expected);
  // Envs 1 and 3 lived on server 1.
  EXPECT_EQ(env.dropped()[0], 0);
  EXPECT_EQ(env.dropped()[1], 1);
  EXPECT_EQ(env.dropped()[2], 0);
  EXPECT_EQ(env.dropped()[3], 1);
  EXPECT_EQ(b.step.dropped[1], 1);
  EXPECT_EQ(b.step.dropped[2], 0);
  EXPECT_EQ(env.stats().dropped_episodes, 2u);
  env.reset(b.all, b.seeds, b.obs);
  env.step(b.actions, b.step);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(env.dropped()[i], 0);
}

// A server lost during a reset of some envs: the reset ones start afresh elsewhere, a
// multi-try episode of an env that was not reset is dropped at its next step.
TEST(EnvReconnectTest, LossDuringResetDropsOtherInFlightEpisodes) {
  auto s0 = startServer();
  auto s1 = startServer();
  auto c = fastRecovery({s0.address, s1.address}, 4);
  c.max_tries = 3;
  c.reward = {rl::RewardType::kSparse, 1e-4};
  GrpcVecEnv env(c);
  Buffers b(env);
  env.reset(b.all, b.seeds, b.obs);
  s1.process->kill();
  const std::vector<std::uint8_t> mask{0, 1, 0, 0};  // env 1 on the dead server; env 3 too
  env.reset(mask, b.seeds, b.obs);
  EXPECT_NEAR(b.obs.desired_goal(2, 1), 1.12, 0.01);
  EXPECT_EQ(env.envServers()[1], 0);
  EXPECT_EQ(env.envServers()[3], 0);
  env.step(b.actions, b.step);
  EXPECT_EQ(env.dropped()[0], 0);
  EXPECT_EQ(env.dropped()[1], 0);
  EXPECT_EQ(env.dropped()[2], 0);
  EXPECT_EQ(env.dropped()[3], 1);
  EXPECT_EQ(b.step.truncated[3], 1);
  EXPECT_EQ(b.step.truncated[1], 0);
  EXPECT_EQ(env.stats().dropped_episodes, 1u);
}

TEST(EnvReconnectTest, GivesUpWithClearError) {
  auto server = startServer();
  auto c = fastRecovery({server.address}, 1);
  c.reconnect.give_up_after = 500ms;
  GrpcVecEnv env(c);
  Buffers b(env);
  env.reset(b.all, b.seeds, b.obs);
  server.process->kill();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    env.step(b.actions, b.step);
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no server answered"), std::string::npos) << e.what();
  }
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, 500ms);
  EXPECT_LT(waited, 10s);
}

}  // namespace
}  // namespace reach::agent
