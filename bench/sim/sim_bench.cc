// In-process cost of the simulation core: one-step episodes (reset + execute to stable)
// and single physics steps, on one thread.
#include <benchmark/benchmark.h>

#include <array>
#include <memory>

#include "reach/common/action_space.h"
#include "reach/common/rng.h"
#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"
#include "reach/sim/sim_world.h"

namespace {

using reach::sim::SimWorld;

struct Fixture {
  std::shared_ptr<const reach::sim::SceneConfig> scene =
      reach::sim::loadSceneConfig(reach::sim::defaultSceneFile());
  std::shared_ptr<const reach::sim::RobotModel> model =
      reach::sim::loadRobotModel(scene->robot_urdf, scene->tool_frame);
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// Random A3 joint targets, one episode per iteration, at the rate given by range(0).
void BM_Episode(benchmark::State& state) {
  reach::sim::SessionOptions opts;
  opts.physics_rate_hz = static_cast<double>(state.range(0));
  SimWorld world(fixture().model, fixture().scene, opts, 42);
  const auto a3 = *reach::findActionSpace("A3");
  reach::Rng rng(7);
  std::array<double, 6> targets{};
  double steps = 0, settled = 0;
  for (auto _ : state) {
    world.reset({});
    for (int j = 0; j < 6; ++j) targets[j] = rng.uniform(a3.low[j], a3.high[j]);
    const auto r = world.execute(targets, reach::sim::TargetKind::kAbsolute);
    steps += r.physics_steps;
    settled += r.settled ? 1 : 0;
    benchmark::DoNotOptimize(r.distance);
  }
  const double n = static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
  state.counters["steps_per_episode"] = steps / n;
  state.counters["settled_fraction"] = settled / n;
}
BENCHMARK(BM_Episode)->Arg(240)->Arg(1000)->Unit(benchmark::kMicrosecond);

// One physics step: a tiny timeout makes execute run exactly one step.
void BM_PhysicsStep(benchmark::State& state) {
  reach::sim::SessionOptions opts;
  opts.physics_rate_hz = static_cast<double>(state.range(0));
  opts.timeout_s = 1.0 / opts.physics_rate_hz;
  SimWorld world(fixture().model, fixture().scene, opts, 42);
  world.reset({});
  const std::array<double, 6> targets{0.5, -0.6, 1.0, 0.3, 0.8, -0.5};
  int k = 0;
  for (auto _ : state) {
    // Alternate targets so the arm keeps moving instead of resting in contact-free sleep.
    std::array<double, 6> t = targets;
    if (++k % 200 < 100)
      for (double& v : t) v = -0.5 * v;
    const auto r = world.execute(t, reach::sim::TargetKind::kAbsolute);
    benchmark::DoNotOptimize(r.physics_steps);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PhysicsStep)->Arg(240)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
