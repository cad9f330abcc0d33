// reach-a1-ceiling: the best any A1 policy (joints 1-3) can do on the evaluation targets in
// this scene. Executes a grid of A1 joint commands in the real simulation (contacts and the
// servo's stall on the table included), then, per target, a pattern search from the five
// best grid commands; prints the success rates an optimal A1 policy would reach.
// Usage: reach-a1-ceiling [episodes=500] [evaluation seed=987654321]
// Measured (2-core dev machine, ~6 min): avg d 0.0212 m; success 1.000 / 0.974 / 0.926 /
// 0.890 / 0.856 / 0.804 at 20 / 15 / 10 / 7 / 5 / 3 cm.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "reach/common/rng.h"
#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"
#include "reach/sim/sim_world.h"

namespace {

using reach::sim::SimWorld;
using Command = std::array<double, 3>;
constexpr double kPi = std::numbers::pi;
constexpr Command kLow{-kPi / 2, -kPi / 2, 0.0}, kHigh{kPi / 2, 0.0, kPi};  // facts: A1

// Where the tool point comes to rest after executing an A1 command from the reset pose.
Eigen::Vector3d rest(SimWorld& w, const Command& c) {
  reach::sim::ResetSpec spec;
  spec.seed = 1;
  w.reset(spec);
  const std::array<double, 6> q{c[0], c[1], c[2], 0, 0, 0};
  return w.execute(q, reach::sim::TargetKind::kAbsolute).observation.end_effector;
}

struct Grid {
  std::vector<Command> commands;
  std::vector<Eigen::Vector3d> points;
};

Grid restingGrid(SimWorld& w, const std::array<int, 3>& n) {
  Grid g;
  for (int a = 0; a < n[0]; ++a)
    for (int b = 0; b < n[1]; ++b)
      for (int c = 0; c < n[2]; ++c) {
        const std::array<int, 3> idx{a, b, c};
        Command q;
        for (int j = 0; j < 3; ++j) q[j] = kLow[j] + (kHigh[j] - kLow[j]) * idx[j] / (n[j] - 1);
        g.commands.push_back(q);
        g.points.push_back(rest(w, q));
      }
  return g;
}

// Coordinate pattern search with halving steps; returns the best distance found.
double patternSearch(SimWorld& w, Command q, double d, const Eigen::Vector3d& target) {
  for (double step = 0.05; step > 0.002; step *= 0.5) {
    for (bool improved = true; improved;) {
      improved = false;
      for (int j = 0; j < 3; ++j)
        for (double s : {-step, step}) {
          Command t = q;
          t[j] = std::clamp(t[j] + s, kLow[j], kHigh[j]);
          const double dt = (rest(w, t) - target).norm();
          if (dt < d - 1e-5) d = dt, q = t, improved = true;
        }
    }
  }
  return d;
}

double bestDistance(SimWorld& w, const Grid& g, const Eigen::Vector3d& target) {
  std::vector<int> order(g.points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::partial_sort(order.begin(), order.begin() + 5, order.end(), [&](int i, int j) {
    return (g.points[i] - target).squaredNorm() < (g.points[j] - target).squaredNorm();
  });
  double best = 1e9;
  for (int k = 0; k < 5; ++k) {
    const int i = order[k];
    best = std::min(best, patternSearch(w, g.commands[i], (g.points[i] - target).norm(), target));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 500;
  const std::uint64_t eval_seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 987654321ULL;
  const auto scene = reach::sim::loadSceneConfig(reach::sim::defaultSceneFile());
  const auto model = reach::sim::loadRobotModel(scene->robot_urdf, scene->tool_frame);
  SimWorld w(model, scene, {}, 1);
  const Grid grid = restingGrid(w, {48, 32, 48});
  const std::array<double, 6> thresholds{0.20, 0.15, 0.10, 0.07, 0.05, 0.03};
  std::array<int, 6> hits{};
  double sum = 0;
  for (int k = 0; k < episodes; ++k) {
    reach::sim::ResetSpec spec;  // the target evaluation episode k draws (its reset seed)
    spec.seed = reach::Rng::derived(eval_seed, static_cast<std::uint64_t>(k)).next();
    const double d = bestDistance(w, grid, w.reset(spec).target);
    sum += d;
    for (std::size_t t = 0; t < thresholds.size(); ++t) hits[t] += d < thresholds[t];
  }
  std::printf("A1 optimum on %d evaluation targets (seed %llu): avg d %.4f m\n", episodes,
              static_cast<unsigned long long>(eval_seed), sum / episodes);
  for (std::size_t t = 0; t < thresholds.size(); ++t)
    std::printf("  %2.0f cm: %.3f\n", thresholds[t] * 100, hits[t] / static_cast<double>(episodes));
}
