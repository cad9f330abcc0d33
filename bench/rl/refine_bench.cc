// One refined action (LocalRefiner, the default experiment's settings: 3 steps, 64
// neighbours) on a full replay of one-step episodes whose achieved goal is a smooth function
// of the action, as the arm's is. The default job refines about half its exploration actions
// on the learner's thread, so this cost sits on its critical path.
#include <benchmark/benchmark.h>

#include <cmath>

#include "reach/common/rng.h"
#include "reach/rl/local_refiner.h"

namespace reach::rl {
namespace {

constexpr int kObs = 12, kGoal = 3, kAct = 6;

void outcome(const VecR& a, VecR& g) {
  g(0) = std::sin(a(0)) * (0.5f + 0.3f * std::cos(a(1) + a(2)));
  g(1) = std::cos(a(0)) * (0.5f + 0.3f * std::cos(a(1) + a(2)));
  g(2) = 0.3f * std::sin(a(1)) + 0.1f * a(3) * a(4) + 0.05f * a(5);
}

void BM_Refine(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  ReplayBuffer replay({kObs, kGoal, kAct}, size);
  EpisodeBuffer ep({kObs, kGoal, kAct}, 1);
  Rng rng(1);
  const VecR zeros = VecR::Zero(kObs), goal0 = VecR::Zero(kGoal);
  VecR a(kAct);
  VecR achieved(kGoal), action(kAct), desired(kGoal);
  for (int e = 0; e < size; ++e) {
    for (int i = 0; i < kAct; ++i) a(i) = static_cast<Real>(rng.uniform(-1, 1));
    outcome(a, achieved);
    ep.clear();
    ep.append(zeros, goal0, goal0, a, 0.0f, zeros, achieved, true, false);
    replay.addEpisode(ep);
  }
  RefineConfig config;
  config.iterations = 3;
  LocalRefiner refiner(kAct, kGoal, config);
  int k = 0;
  for (auto _ : state) {  // no allocation: only the refinement is timed
    for (int i = 0; i < kAct; ++i) a(i) = static_cast<Real>(rng.uniform(-0.9, 0.9));
    outcome(a, desired);
    action = (a.array() + 0.05f * static_cast<Real>((k++ % 3) - 1)).cwiseMin(1).cwiseMax(-1);
    refiner.refine(replay, desired, action);
    benchmark::DoNotOptimize(action.data());
  }
  state.counters["full_scans"] = static_cast<double>(refiner.fullScans()) / state.iterations();
}

BENCHMARK(BM_Refine)->ArgName("replay")->Arg(20000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace reach::rl
