// Same seed and same calls give bit-identical observations.
#include <gtest/gtest.h>

#include "reach/common/action_space.h"
#include "reach/common/rng.h"
#include "sim_fixture.h"

namespace reach::sim {
namespace {

using namespace testing;

std::vector<std::array<double, 12>> run(std::uint64_t seed, bool physical) {
  SessionOptions o;
  o.physical_cylinder = physical;
  o.timeout_s = 1.0;
  auto world = makeWorld(seed, o);
  const auto a3 = *findActionSpace("A3");
  Rng rng(seed + 100);
  std::vector<std::array<double, 12>> out;
  for (int ep = 0; ep < 20; ++ep) {
    out.push_back(world->reset({}).flat());
    std::vector<double> q(6);
    for (int j = 0; j < 6; ++j) q[j] = rng.uniform(a3.low[j], a3.high[j]);
    out.push_back(world->execute(q, TargetKind::kAbsolute).observation.flat());
  }
  return out;
}

TEST(Determinism, SameSeedSameObservations) {
  EXPECT_EQ(run(7, false), run(7, false));
  EXPECT_EQ(run(7, true), run(7, true));
  EXPECT_NE(run(7, false), run(8, false));
}

// reset clears cached contacts and the solver and restores the cylinder's whole state (its
// world inertia included), so an episode does not depend on the ones before it (same explicit
// target, same action, different histories), with the ghost marker and with a physical
// cylinder that earlier episodes pushed and tipped.
TEST(Determinism, EpisodeIndependentOfHistory) {
  const std::vector<double> q = {0.3, -1.2, 1.6, 0.2, 0.9, -0.4};  // ends on the table
  const ResetSpec spec{.mode = TargetMode::kExplicit, .target = Eigen::Vector3d(0.3, 0.1, 0)};
  const auto a3 = *findActionSpace("A3");
  for (const bool physical : {false, true}) {
    SCOPED_TRACE(physical ? "physical cylinder" : "ghost marker");
    SessionOptions o;
    o.physical_cylinder = physical;
    auto fresh = makeWorld(1, o);
    fresh->reset(spec);
    const auto expected = fresh->execute(q, TargetKind::kAbsolute).observation;
    auto used = makeWorld(2, o);
    Rng rng(5);
    playRandomEpisodes(*used, 20, rng, a3.low, a3.high);
    used->reset(spec);
    const auto got = used->execute(q, TargetKind::kAbsolute).observation;
    EXPECT_EQ(got.flat(), expected.flat());
    EXPECT_EQ(got.qd, expected.qd);
    EXPECT_EQ(got.cylinder, expected.cylinder);
    EXPECT_EQ(got.cylinder_axis, expected.cylinder_axis);
  }
}

}  // namespace
}  // namespace reach::sim
