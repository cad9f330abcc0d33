// In-process cost of the simulation core: one-step episodes (reset + execute to stable)
// and single physics steps, on one thread.
#include <benchmark/benchmark.h>

#include <array>
#include <memory>
#include <vector>

#include "reach/common/action_space.h"
#include "reach/common/rng.h"
#include "reach/sim/kinematics.h"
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

using Targets = std::array<double, 6>;

// Random A3 joint targets; with `clear_of_table`, only poses whose elbow, wrist and tool
// stay 0.14 m above the table top (the arm never touches it).
std::vector<Targets> drawTargets(bool clear_of_table, int count) {
  const auto a3 = *reach::findActionSpace("A3");
  const auto& f = fixture();
  reach::Rng rng(7);
  std::vector<Targets> out;
  while (static_cast<int>(out.size()) < count) {
    Targets t{};
    for (int j = 0; j < 6; ++j) t[j] = rng.uniform(a3.low[j], a3.high[j]);
    if (clear_of_table) {
      const auto fk = reach::sim::forwardKinematics(*f.model, f.scene->world_from_base, t);
      double z = fk.tool.translation().z();
      for (std::size_t i = 3; i < fk.link_frames.size(); ++i)
        z = std::min(z, fk.link_frames[i].translation().z());
      if (z < 1.2) continue;
    }
    out.push_back(t);
  }
  return out;
}

// One episode (reset + execute until stable) per iteration, at the rate given by range(0).
void runEpisodes(benchmark::State& state, const std::vector<Targets>& targets) {
  reach::sim::SessionOptions opts;
  opts.physics_rate_hz = static_cast<double>(state.range(0));
  SimWorld world(fixture().model, fixture().scene, opts, 42);
  double steps = 0, settled = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    world.reset({});
    const auto r = world.execute(targets[k++ % targets.size()], reach::sim::TargetKind::kAbsolute);
    steps += r.physics_steps;
    settled += r.settled ? 1 : 0;
    benchmark::DoNotOptimize(r.distance);
  }
  const double n = static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
  state.counters["steps_per_episode"] = steps / n;
  state.counters["settled_fraction"] = settled / n;
  state.counters["timeout_fraction"] = 1.0 - settled / n;
}

// Uniform random A3 targets: about two thirds of them drive the arm into the table.
void BM_Episode(benchmark::State& state) { runEpisodes(state, drawTargets(false, 4096)); }
BENCHMARK(BM_Episode)->Arg(240)->Arg(1000)->Unit(benchmark::kMicrosecond);

// A3 targets that keep the arm clear of the table: the servo's free-motion cost.
void BM_EpisodeFree(benchmark::State& state) { runEpisodes(state, drawTargets(true, 4096)); }
BENCHMARK(BM_EpisodeFree)->Arg(240)->Arg(1000)->Unit(benchmark::kMicrosecond);

// reset alone (arm to zero, new target drawn, contacts and solver cleared).
void BM_Reset(benchmark::State& state) {
  SimWorld world(fixture().model, fixture().scene, {}, 42);
  for (auto _ : state) benchmark::DoNotOptimize(world.reset({}).end_effector);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Reset)->Unit(benchmark::kMicrosecond);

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
