#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "reach/rl/her.h"

namespace reach::rl {
namespace {

constexpr TransitionDims kDims{3, 2, 1};

// Episode `id` of `len` steps: obs(0) = id, obs(1) = t; the achieved goal after step t is
// (t + 1, id) and the desired goal (100, 100), which is never reached.
EpisodeBuffer makeEpisode(int id, int len, bool terminal_last = true) {
  EpisodeBuffer ep(kDims);
  for (int t = 0; t < len; ++t) {
    VecR o(3), o2(3), ag(2), ag2(2), dg(2), a(1);
    o << id, t, 100;
    o2 << id, t + 1, 100;
    ag << t, id;
    ag2 << t + 1, id;
    dg << 100, 100;
    a << 0.5f;
    ep.append(o, ag, dg, a, -1.0f, o2, ag2, terminal_last && t + 1 == len, false);
  }
  return ep;
}

TEST(ReplayBuffer, WrapAroundInvalidatesOverwrittenEpisodes) {
  ReplayBuffer rb(kDims, 5);
  for (int id = 0; id < 3; ++id) rb.addEpisode(makeEpisode(id, 2));
  // Episode 2 occupies slots 4 and 0; overwriting slot 0 kills the rest of episode 0 (slot 1).
  EXPECT_EQ(rb.size(), 5);
  EXPECT_EQ(rb.validCount(), 4);
  EXPECT_EQ(rb.episodeLength(1), 0);
  EXPECT_EQ(rb.episodeStart(0), 4);
  EXPECT_EQ(rb.episodeLength(0), 2);
  EXPECT_EQ(rb.obs(0, 0), 2.0f);
  EXPECT_EQ(rb.obs(1, 0), 1.0f);
  Rng rng(1);
  std::set<int> seen;
  for (int i = 0; i < 2000; ++i) seen.insert(rb.sampleIndex(rng));
  EXPECT_EQ(seen, (std::set<int>{0, 2, 3, 4}));
}

TEST(ReplayBuffer, SamplesUniformly) {
  ReplayBuffer rb(kDims, 10);
  for (int id = 0; id < 10; ++id) rb.addEpisode(makeEpisode(id, 1));
  Rng rng(2);
  std::vector<int> counts(10, 0);
  for (int i = 0; i < 20000; ++i) ++counts[rb.sampleIndex(rng)];
  for (int c : counts) EXPECT_NEAR(c, 2000, 200);
}

TEST(ReplayBuffer, SaveLoadRestoresContents) {
  ReplayBuffer a(kDims, 7), b(kDims, 7);
  for (int id = 0; id < 4; ++id) a.addEpisode(makeEpisode(id, 3));
  nn::BinaryWriter w;
  a.save(w);
  nn::BinaryReader r(w.bytes());
  b.load(r);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.validCount(), b.validCount());
  for (int i = 0; i < 7; ++i) EXPECT_EQ(a.episodeStart(i), b.episodeStart(i));
}

// Frames that come with observations (an actor that reads pixels) stay with their slot:
// through wrap-around, HER sampling (Batch::slot) and a checkpoint.
TEST(ReplayBuffer, KeepsEachObservationsFrameWithItsSlot) {
  constexpr TransitionDims dims{3, 2, 1, 4};
  const auto episode = [&](int id) {
    EpisodeBuffer ep(dims);
    VecR o(3), ag(2), dg(2), a(1);
    o << id, 0, 0;
    ag << 0, id;
    dg << 1, 1;
    a << 0;
    const std::uint8_t frame[4] = {static_cast<std::uint8_t>(id), 7, 8, 9};
    ep.append(o, ag, dg, a, 0.0f, o, ag, true, false, frame);
    EXPECT_THROW(ep.append(o, ag, dg, a, 0.0f, o, ag, true, false), std::invalid_argument);
    return ep;
  };
  ReplayBuffer a(dims, 5), b(dims, 5);
  for (int id = 0; id < 8; ++id) a.addEpisode(episode(id));
  HerSampler sampler(HerConfig{}, RewardFunction{});
  Batch batch(dims, 32);
  Rng rng(3);
  sampler.sample(a, 32, rng, batch);
  for (int j = 0; j < 32; ++j) {
    const std::uint8_t* f = a.pixelsAt(batch.slot[j]);
    EXPECT_EQ(f[0], static_cast<std::uint8_t>(batch.obs(0, j)));
    EXPECT_EQ(f[3], 9);
  }
  nn::BinaryWriter w;
  a.save(w);
  nn::BinaryReader r(w.bytes());
  b.load(r);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_TRUE(r.atEnd());
}

// Neighbour relabelling: a relabelled sample keeps its action and outcome, and takes the
// observation and goal of the same other episode, the stored goal nearest its outcome.
TEST(Her, NeighbourTakesTheObservationAndGoalOfTheEpisodeWhoseGoalIsNearest) {
  ReplayBuffer rb(kDims, 64);
  // Episode id: observation (id, 0, 0), goal (id, 0), outcome (id + 0.7, 0): nearest the
  // goal of episode id + 1.
  for (int id = 0; id < 40; ++id) {
    EpisodeBuffer ep(kDims);
    VecR o(3), ag(2), dg(2), a(1), ag2(2);
    o << id, 0, 0;
    ag << 0, 0;
    dg << id, 0;
    a << static_cast<Real>(id);
    ag2 << id + 0.7f, 0;
    ep.append(o, ag, dg, a, 0.0f, o, ag2, true, false);
    rb.addEpisode(ep);
  }
  HerConfig cfg;
  cfg.strategy = HerStrategy::kNeighbour;
  cfg.k = 4;
  cfg.neighbour_candidates = 4000;  // every episode is among them
  HerSampler sampler(cfg, RewardFunction{RewardType::kSparse, 0.5});
  Batch b(kDims, 200);
  Rng rng(5);
  sampler.sample(rb, 200, rng, b);
  int relabelled = 0;
  for (int j = 0; j < 200; ++j) {
    const int own = static_cast<int>(b.action(0, j));
    EXPECT_FLOAT_EQ(b.next_achieved(0, j), own + 0.7f);  // the outcome stays
    EXPECT_EQ(b.obs(0, j), b.goal(0, j));                // observation and goal of one episode
    if (b.relabelled(j) == 0) {
      EXPECT_EQ(b.goal(0, j), own);
      continue;
    }
    ++relabelled;
    const int nearest = std::min(own + 1, 39);
    EXPECT_EQ(b.goal(0, j), nearest) << "the nearest stored goal to " << own + 0.7;
    EXPECT_EQ(b.reward(j), own < 39 ? 1.0f : 0.0f);  // 0.3 from it, within 0.5
  }
  EXPECT_GT(relabelled, 120);
}

struct HerCase {
  HerStrategy strategy;
  const char* name;
};

class HerStrategies : public ::testing::TestWithParam<HerCase> {};

TEST_P(HerStrategies, RelabelledGoalsComeFromTheRightStepsAndRewardsAreRecomputed) {
  ReplayBuffer rb(kDims, 64);
  for (int id = 0; id < 6; ++id) rb.addEpisode(makeEpisode(id, 5));
  HerConfig cfg;
  cfg.strategy = GetParam().strategy;
  cfg.k = 4;
  HerSampler sampler(cfg, {RewardType::kSparse, 0.5});
  Batch batch(kDims, 4000);
  Rng rng(3);
  sampler.sample(rb, 4000, rng, batch);
  int relabelled = 0, reached = 0;
  for (int j = 0; j < 4000; ++j) {
    const int id = static_cast<int>(batch.obs(0, j)), t = static_cast<int>(batch.obs(1, j));
    if (batch.relabelled(j) == 0) {
      EXPECT_EQ(batch.goal(0, j), 100.0f);
      EXPECT_EQ(batch.reward(j), 0.0f);
      continue;
    }
    ++relabelled;
    // Goal is the achieved goal (s + 1, id) after some step s of the same episode.
    EXPECT_EQ(batch.goal(1, j), static_cast<float>(id));
    const int s = static_cast<int>(batch.goal(0, j)) - 1;
    switch (GetParam().strategy) {
      case HerStrategy::kFuture:
        EXPECT_GE(s, t);
        EXPECT_LE(s, 4);
        break;
      case HerStrategy::kFinal:
        EXPECT_EQ(s, 4);
        break;
      default:
        EXPECT_GE(s, 0);
        EXPECT_LE(s, 4);
    }
    const bool hit = s == t;
    EXPECT_EQ(batch.reward(j), hit ? 1.0f : 0.0f);
    reached += hit;
  }
  EXPECT_NEAR(relabelled / 4000.0, 0.8, 0.03);
  EXPECT_GT(reached, 0);
}

INSTANTIATE_TEST_SUITE_P(All, HerStrategies,
                         ::testing::Values(HerCase{HerStrategy::kFuture, "future"},
                                           HerCase{HerStrategy::kFinal, "final"},
                                           HerCase{HerStrategy::kEpisode, "episode"}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Her, OneStepEpisodesRelabelWithTheirOwnAchievedGoal) {
  ReplayBuffer rb(kDims, 32);
  for (int id = 0; id < 32; ++id) rb.addEpisode(makeEpisode(id, 1));
  for (HerStrategy s : {HerStrategy::kFuture, HerStrategy::kFinal, HerStrategy::kEpisode}) {
    HerConfig cfg;
    cfg.strategy = s;
    cfg.goal_offset_in_obs = 1;  // obs rows 1..2 play the goal copy inside the observation
    HerSampler sampler(cfg, {RewardType::kDense, 0.05});
    Batch batch(kDims, 500);
    Rng rng(4);
    sampler.sample(rb, 500, rng, batch);
    int relabelled = 0;
    for (int j = 0; j < 500; ++j) {
      if (batch.relabelled(j) == 0) {
        EXPECT_NEAR(batch.reward(j), -std::hypot(99.0f, 100.0f - batch.obs(0, j)), 1e-3);
        continue;
      }
      ++relabelled;
      EXPECT_EQ(batch.goal.col(j), batch.next_achieved.col(j));
      EXPECT_EQ(batch.reward(j), 1.0f);
      EXPECT_EQ(batch.obs(1, j), batch.goal(0, j));
      EXPECT_EQ(batch.obs(2, j), batch.goal(1, j));
      EXPECT_EQ(batch.terminated(j), 1.0f);
    }
    EXPECT_GT(relabelled, 300);
  }
}

TEST(Her, TerminationFollowsTheRelabelledGoalWhenEpisodesEndOnSuccess) {
  ReplayBuffer rb(kDims, 16);
  rb.addEpisode(makeEpisode(0, 4, /*terminal_last=*/false));
  HerConfig cfg;
  cfg.strategy = HerStrategy::kFuture;
  cfg.terminate_on_success = true;
  HerSampler sampler(cfg, {RewardType::kSparse, 0.5});
  Batch batch(kDims, 1000);
  Rng rng(5);
  sampler.sample(rb, 1000, rng, batch);
  for (int j = 0; j < 1000; ++j) {
    EXPECT_EQ(batch.terminated(j), batch.reward(j)) << "terminal exactly when the goal is hit";
  }
}

// One-step episodes whose achieved goal misses the desired one by x = id / 100 m.
ReplayBuffer missesBy(int count) {
  ReplayBuffer rb(kDims, count);
  for (int id = 0; id < count; ++id) {
    EpisodeBuffer ep(kDims);
    VecR o(3), ag(2), dg(2), a(1);
    o << id, 0, 0;
    ag << 0, 0;
    dg << id / 100.0f, 0;
    a << 0;
    ep.append(o, ag, dg, a, 0.0f, o, ag, true, false);
    rb.addEpisode(ep);
  }
  return rb;
}

TEST(Her, ToleranceRelabellingDrawsLooserThresholdsAndRewardsFollowThem) {
  const ReplayBuffer rb = missesBy(100);
  HerConfig cfg;
  cfg.strategy = HerStrategy::kNone;
  cfg.tolerance_fraction = 0.5;
  cfg.tolerance_scale = 8.0;
  HerSampler sampler(cfg, {RewardType::kSparse, 0.05});
  constexpr int kN = 20000;
  Batch batch(kDims, kN);
  Rng rng(7);
  sampler.sample(rb, kN, rng, batch);
  int kept = 0;
  double log_sum = 0;
  for (int j = 0; j < kN; ++j) {
    const float tau = batch.tolerance(j);
    const float d = batch.goal(0, j);
    EXPECT_EQ(batch.reward(j), d < tau ? 1.0f : 0.0f) << "d " << d << " tau " << tau;
    ASSERT_GE(tau, 0.05f * (1 - 1e-6f));
    ASSERT_LE(tau, 0.4f * (1 + 1e-6f));
    if (tau == 0.05f) {
      ++kept;
      continue;
    }
    log_sum += std::log(tau / 0.05);
  }
  EXPECT_NEAR(kept / double(kN), 0.5, 0.02);
  // log-uniform on [1, 8]: the mean of log(scale) is log(8) / 2.
  EXPECT_NEAR(log_sum / (kN - kept), std::log(8.0) / 2, 0.03);
}

TEST(Her, ToleranceRelabellingKeepsHindsightGoalsSuccessful) {
  ReplayBuffer rb(kDims, 32);
  for (int id = 0; id < 32; ++id) rb.addEpisode(makeEpisode(id, 1));
  HerConfig cfg;
  cfg.tolerance_fraction = 1.0;
  HerSampler sampler(cfg, {RewardType::kDense, 0.02});
  Batch batch(kDims, 500);
  Rng rng(8);
  sampler.sample(rb, 500, rng, batch);
  for (int j = 0; j < 500; ++j) {
    const float d = (batch.goal.col(j) - batch.next_achieved.col(j)).norm();
    EXPECT_EQ(batch.reward(j), batch.relabelled(j) > 0 ? 1.0f : -d);
    EXPECT_GT(batch.tolerance(j), 0.02f * (1 - 1e-6f));
  }
}

// With tolerance relabelling an episode that ends on success ends under the sample's own
// threshold: terminal exactly when that threshold is met, relabelled goal or not.
TEST(Her, TerminationFollowsEachSamplesThresholdWithToleranceRelabelling) {
  ReplayBuffer rb(kDims, 16);
  rb.addEpisode(makeEpisode(0, 4, /*terminal_last=*/false));
  HerConfig cfg;
  cfg.strategy = HerStrategy::kFuture;
  cfg.terminate_on_success = true;
  cfg.tolerance_fraction = 1.0;
  cfg.tolerance_scale = 4.0;
  HerSampler sampler(cfg, {RewardType::kSparse, 0.5});
  Batch batch(kDims, 1000);
  Rng rng(9);
  sampler.sample(rb, 1000, rng, batch);
  int loose_hits = 0;
  for (int j = 0; j < 1000; ++j) {
    const float d = (batch.goal.col(j) - batch.next_achieved.col(j)).norm();
    EXPECT_EQ(batch.terminated(j), d < batch.tolerance(j) ? 1.0f : 0.0f) << "d " << d;
    loose_hits += d >= 0.5f && d < batch.tolerance(j);
  }
  EXPECT_GT(loose_hits, 50) << "some samples succeed only at their looser threshold";
}

TEST(Her, NoneKeepsStoredGoals) {
  ReplayBuffer rb(kDims, 16);
  rb.addEpisode(makeEpisode(0, 4));
  HerConfig cfg;
  cfg.strategy = HerStrategy::kNone;
  HerSampler sampler(cfg, {RewardType::kSparse, 0.5});
  Batch batch(kDims, 100);
  Rng rng(6);
  sampler.sample(rb, 100, rng, batch);
  EXPECT_EQ(batch.relabelled.head(100).sum(), 0.0f);
  EXPECT_EQ(batch.goal.row(0).head(100).minCoeff(), 100.0f);
}

}  // namespace
}  // namespace reach::rl
