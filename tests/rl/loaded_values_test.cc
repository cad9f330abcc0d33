// Every value an agent file hands the replay buffer, the normalisers and the agent is checked
// before use: positions that would index outside the ring, an episode a slot is not part of
// (HER would read past it), a random state the generator cannot leave, an unknown reward type.
// The files here carry valid checksums, so only the range checks stand between them and use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>

#include "archive_file_checks.h"
#include "reach/common/checksum.h"
#include "reach/rl/her.h"
#include "reach/rl/normalizer.h"
#include "reach/rl/sac.h"
#include "reach/rl/td3.h"
#include "temp_path.h"

namespace reach::rl {
namespace {

constexpr TransitionDims kDims{3, 2, 1};
constexpr int kCapacity = 6;

using reach::test::expectRefused;

template <typename T>
void patch(std::string& bytes, std::size_t at, T value) {
  ASSERT_LE(at + sizeof value, bytes.size());
  std::memcpy(bytes.data() + at, &value, sizeof value);
}

EpisodeBuffer episode(int len) {
  EpisodeBuffer ep(kDims);
  VecR o = VecR::Zero(3), g = VecR::Zero(2), a = VecR::Zero(1);
  for (int t = 0; t < len; ++t) ep.append(o, g, g, a, -1.0f, o, g, t + 1 == len, false);
  return ep;
}

// Two episodes of 2 steps in a ring of 6: slots 0..3 filled, position 4.
std::string savedReplay(const std::function<void(ReplayBuffer&)>& edit = {}) {
  ReplayBuffer rb(kDims, kCapacity);
  rb.addEpisode(episode(2));
  rb.addEpisode(episode(2));
  if (edit) edit(rb);
  nn::BinaryWriter w;
  rb.save(w);
  return w.bytes();
}

// Offsets in the replay section: tag (4 + 6), capacity, position, size, valid count (int
// each), episodes added (int64); the slots' (start, length) pairs end it.
constexpr std::size_t kPos = 14, kSize = 18, kValid = 22, kEpisodes = 26;
std::size_t slotAt(const std::string& bytes, int i) { return bytes.size() - 8 * (kCapacity - i); }

std::function<void()> loadReplay(const std::string& bytes) {
  return [bytes] {
    ReplayBuffer rb(kDims, kCapacity);
    nn::BinaryReader r(bytes);
    rb.load(r);
  };
}

TEST(LoadedReplay, TheSavedRingLoads) { EXPECT_NO_THROW(loadReplay(savedReplay())()); }

TEST(LoadedReplay, PositionsOutsideTheRingAreRefused) {
  const std::string good = savedReplay();
  const auto with = [&](std::size_t at, auto v) {
    std::string b = good;
    patch(b, at, v);
    return loadReplay(b);
  };
  expectRefused(with(kPos, 6), "section 'replay': position 6 outside [0, 5]");
  expectRefused(with(kPos, -1), "position -1 outside");
  expectRefused(with(kSize, 7), "size 7 outside [0, 6]");
  expectRefused(with(kSize, -3), "size -3 outside");
  // Not full, so the next episode must go where the filled part ends.
  expectRefused(with(kPos, 5), "position 5 of a ring filled to 4");
  expectRefused(with(kValid, 3), "valid count 3, but 4 slots hold an episode");
  expectRefused(with(kEpisodes, std::int64_t{-1}), "episodes added -1");
}

TEST(LoadedReplay, SlotsOutsideTheirEpisodeAreRefused) {
  const std::string good = savedReplay();
  const auto with = [&](int slot, std::int32_t start, std::int32_t len) {
    std::string b = good;
    patch(b, slotAt(b, slot), start);
    patch(b, slotAt(b, slot) + 4, len);
    return loadReplay(b);
  };
  EXPECT_NO_THROW(with(1, 0, 2)());
  expectRefused(with(1, 6, 2), "slot 1 of 4 filled claims an episode of 2 steps from slot 6");
  expectRefused(with(1, -1, 2), "from slot -1");
  expectRefused(with(1, 0, 7), "an episode of 7 steps");
  expectRefused(with(1, 0, -2), "an episode of -2 steps");
  // HER draws the future of slot 3 from (3 - start) steps into an episode of one step.
  expectRefused(with(3, 0, 1), "slot 3 of 4 filled claims an episode of 1 steps from slot 0");
  // Slots past the filled part were never written (sampling never reaches them).
  expectRefused(with(5, 5, 1), "slot 5 of 4 filled");
}

// An agent may go on after a load it caught (the fuzz target does): what it samples must not
// be the positions that were refused.
TEST(LoadedReplay, AFailedLoadLeavesAnEmptyRing) {
  std::string bad = savedReplay();
  patch(bad, kValid, 1);
  patch(bad, slotAt(bad, 0), std::int32_t{0});
  ReplayBuffer rb(kDims, kCapacity);
  rb.addEpisode(episode(3));
  nn::BinaryReader r(bad);
  EXPECT_THROW(rb.load(r), std::runtime_error);
  EXPECT_EQ(rb.size(), 0);
  EXPECT_EQ(rb.validCount(), 0);
  for (int i = 0; i < kCapacity; ++i) EXPECT_EQ(rb.episodeLength(i), 0);
  rb.addEpisode(episode(2));
  Rng rng(1);
  EXPECT_LT(rb.sampleIndex(rng), 2);
}

TEST(LoadedReplay, FlagsAndRewardsMustBeWhatEpisodesStore) {
  expectRefused(loadReplay(savedReplay([](ReplayBuffer& rb) { rb.terminated(1) = 0.5f; })),
                "neither 0 nor 1");
  expectRefused(loadReplay(savedReplay([](ReplayBuffer& rb) { rb.success(0) = -1.0f; })),
                "neither 0 nor 1");
  expectRefused(loadReplay(savedReplay([](ReplayBuffer& rb) {
                  rb.reward(2) = std::numeric_limits<Real>::quiet_NaN();
                })),
                "section 'replay': a 6x1 matrix holds a non-finite value");
}

TEST(LoadedNormalizer, CountClipEpsilonAndMomentsAreRangeChecked) {
  // Tag (4 + 10), dimension (4), then count, clip, epsilon (double each).
  constexpr std::size_t kCount = 18, kClip = 26, kEps = 34;
  Normalizer n(2, 5.0);
  MatR x(2, 3);
  x << 1, 2, 3, 4, 5, 7;
  n.update(x);
  nn::BinaryWriter w;
  n.save(w);
  const auto with = [&](std::size_t at, double v) {
    std::string b = w.bytes();
    patch(b, at, v);
    return [b] {
      Normalizer m(2);
      nn::BinaryReader r(b);
      m.load(r);
    };
  };
  EXPECT_NO_THROW(with(kCount, 3.0)());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expectRefused(with(kCount, -1.0), "section 'normalizer': count -1");
  expectRefused(with(kCount, nan), "count nan");
  expectRefused(with(kClip, 0.0), "clip 0");
  expectRefused(with(kClip, std::numeric_limits<double>::infinity()), "clip inf");
  expectRefused(with(kEps, -1e-8), "epsilon");
  std::string negative_m2 = w.bytes();
  patch(negative_m2, negative_m2.size() - 8, -4.0);  // the last sum of squares
  expectRefused(
      [&] {
        Normalizer m(2);
        nn::BinaryReader r(negative_m2);
        m.load(r);
      },
      "negative");
}

OffPolicyConfig smallAgent() {
  OffPolicyConfig c;
  c.obs_dim = 6;
  c.goal_dim = 2;
  c.action_dim = 2;
  c.hidden = {16, 16};
  c.buffer_size = 64;
  c.her.goal_offset_in_obs = 2;
  return c;
}

// An agent file with one field replaced and its checksum made good again.
void rewrite(const std::string& path, const std::function<void(std::string&)>& edit) {
  std::string body = nn::loadBytes(path);
  body.resize(body.size() - sizeof(std::uint64_t));
  edit(body);
  const std::uint64_t sum = fnv1a64(body);
  body.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  nn::saveBytes(path, body);
}

// Header (4 + 19, version), the agent's tag (4 + 3) and dimensions (3 ints): then environment
// steps, updates (int64 each), the two random states (48 bytes each), reward type and threshold.
constexpr std::size_t kEnvSteps = 46, kUpdates = 54, kRng = 62, kEvalRng = 110, kReward = 158,
                      kThreshold = 162;

TEST(LoadedAgent, CountersRandomStatesAndRewardAreRangeChecked) {
  const std::string path = nn::test::tempPath("agent_values.bin");
  Td3 agent(smallAgent());
  const auto lie = [&](const std::function<void(std::string&)>& edit) {
    agent.save(path);
    rewrite(path, edit);
    return [&] { agent.load(path); };
  };
  EXPECT_NO_THROW(lie([](std::string&) {})());
  expectRefused(lie([](std::string& b) { patch(b, kEnvSteps, std::int64_t{-5}); }),
                "environment steps -5 is negative");
  expectRefused(lie([](std::string& b) { patch(b, kUpdates, std::int64_t{-1}); }),
                "updates -1 is negative");
  const Rng::State zero{};
  expectRefused(lie([&](std::string& b) { patch(b, kRng, zero); }),
                "the agent's random state is not one the generator can reach");
  Rng::State cached = Rng(4).state();
  cached.has_cached_normal = 2;
  expectRefused(lie([&](std::string& b) { patch(b, kEvalRng, cached); }),
                "the evaluation's random state");
  expectRefused(lie([](std::string& b) { patch(b, kReward, 7); }), "reward type 7 is unknown");
  // The seeds of the episodes in flight: their count (before the replay flag) must fit the file.
  expectRefused(lie([](std::string& b) { patch(b, b.size() - 5, std::uint32_t{1000}); }),
                "environment count 1000 out of range");
  expectRefused(lie([](std::string& b) { patch(b, kThreshold, -0.1); }), "reward threshold -0.1");
  expectRefused(
      lie([](std::string& b) { patch(b, kThreshold, std::numeric_limits<double>::quiet_NaN()); }),
      "reward threshold nan");
  std::filesystem::remove(path);
}

// alpha = exp(log alpha) is a float: above e^88.7 it is infinite and every actor loss NaN.
TEST(LoadedAgent, SacLogAlphaMustGiveAFiniteAlpha) {
  const std::string path = nn::test::tempPath("sac_alpha.bin");
  OffPolicyConfig c = smallAgent();
  c.initial_alpha = 0.05;
  Sac agent(c);
  agent.save(path);
  // From the end: the checksum (8), the replay flag (1), no seeds (4), the vector steps (8),
  // alpha's optimiser (tag 8, step 8, two 1x1 float vectors of 24), then log alpha.
  const std::size_t from_end = 8 + 1 + 4 + 8 + 64 + sizeof(Real);
  {
    const std::string bytes = nn::loadBytes(path);
    Real stored = 0;
    std::memcpy(&stored, bytes.data() + bytes.size() - from_end, sizeof stored);
    ASSERT_EQ(stored, static_cast<Real>(std::log(0.05)));
  }
  const auto with = [&](Real log_alpha) {
    agent.save(path);
    rewrite(path, [&](std::string& b) { patch(b, b.size() + 8 - from_end, log_alpha); });
    return [&] { agent.load(path); };
  };
  EXPECT_NO_THROW(with(Real(-60))());  // a tiny fixed alpha is fine
  expectRefused(with(Real(89)), "sac: log alpha 89");
  expectRefused(with(std::numeric_limits<Real>::infinity()), "log alpha inf");
  std::filesystem::remove(path);
}

// Through the agent file, as reach-agent --resume reads it: the replay's checks name the file.
TEST(LoadedAgent, ReplayThatLiesIsRefusedNamingTheFile) {
  const std::string path = nn::test::tempPath("agent_replay.bin");
  Td3 agent(smallAgent());
  agent.save(path, /*include_replay=*/true);
  EXPECT_NO_THROW(agent.load(path));
  // The replay section ends the file: its last slot's length, just before the checksum.
  rewrite(path, [](std::string& b) { patch(b, b.size() - 4, std::int32_t{3}); });
  expectRefused([&] { agent.load(path); }, "agent file " + path + ": checkpoint: section 'replay'");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace reach::rl
