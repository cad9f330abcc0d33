// Gradient updates per second of TD3 and SAC on a filled replay buffer (one thread), for the
// paper's sizes: obs 12 + goal 3, action 6. "terminal" fills the buffer with one-step episodes
// (no target networks needed), "nonterminal" with 10-step episodes that never terminate.
// The label names the kernel path too: run once plain (AVX2 where the CPU has it) and once
// with REACH_SIMD=generic to compare. BM_TwinLanes: the default experiment's shape (128 x 128,
// batch 64, one-step episodes) with the second critic on a worker thread (lanes 2) or not;
// wall-clock time, since two threads work.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "reach/nn/simd_dispatch.h"
#include "reach/rl/sac.h"
#include "reach/rl/td3.h"

namespace reach::rl {
namespace {

constexpr int kObs = 12, kGoal = 3, kAct = 6;

void fill(OffPolicyAgent& agent, bool terminal) {
  Rng rng(1);
  const int len = terminal ? 1 : 10;
  EpisodeBuffer ep({kObs, kGoal, kAct}, len);
  auto random = [&](int n) {
    VecR v(n);
    for (int i = 0; i < n; ++i) v(i) = static_cast<Real>(rng.uniform(-1, 1));
    return v;
  };
  for (int e = 0; e < 5000 / len; ++e) {
    ep.clear();
    for (int t = 0; t < len; ++t) {
      ep.append(random(kObs), random(kGoal), random(kGoal), random(kAct), 0.0f, random(kObs),
                random(kGoal), terminal, false);
    }
    agent.storeEpisode(ep);
  }
}

OffPolicyConfig paperSizes() {
  OffPolicyConfig c;
  c.obs_dim = kObs;
  c.goal_dim = kGoal;
  c.action_dim = kAct;
  return c;
}

template <typename Agent>
void BM_Update(benchmark::State& state) {
  OffPolicyConfig c = paperSizes();
  c.hidden = {static_cast<int>(state.range(0)), static_cast<int>(state.range(0))};
  c.batch_size = static_cast<int>(state.range(1));
  c.buffer_size = 10000;
  const bool terminal = state.range(2) != 0;
  Agent agent(c);
  fill(agent, terminal);
  agent.train(10);
  for (auto _ : state) agent.train(1);
  state.counters["updates_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(std::string(terminal ? "terminal " : "nonterminal ") + nn::simd::kernelName());
}

template <typename Agent>
void BM_TwinLanes(benchmark::State& state) {
  OffPolicyConfig c = paperSizes();
  c.hidden = {128, 128};
  c.batch_size = 64;
  c.buffer_size = 10000;
  Agent agent(c);
  agent.setSecondThread(state.range(0) == 2);
  fill(agent, true);
  agent.train(10);
  for (auto _ : state) agent.train(1);
  state.counters["updates_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"width", "batch", "terminal"});
  for (int w : {64, 256}) {
    for (int batch : {64, 256}) {
      for (int t : {1, 0}) b->Args({w, batch, t});
    }
  }
  b->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_Update<Td3>)->Apply(args);
BENCHMARK(BM_Update<Sac>)->Apply(args);
BENCHMARK(BM_TwinLanes<Td3>)
    ->ArgName("lanes")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TwinLanes<Sac>)
    ->ArgName("lanes")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace reach::rl

BENCHMARK_MAIN();
