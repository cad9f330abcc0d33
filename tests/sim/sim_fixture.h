#pragma once
// Shared, load-once HoLLiE scene and model for the sim tests.
#include <array>
#include <memory>
#include <span>
#include <vector>

#include "reach/common/rng.h"
#include "reach/sim/kinematics.h"
#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"
#include "reach/sim/sim_world.h"

namespace reach::sim::testing {

inline const std::shared_ptr<const SceneConfig>& hollieScene() {
  static const auto scene = loadSceneConfig(defaultSceneFile());
  return scene;
}
inline const std::shared_ptr<const RobotModel>& hollieModel() {
  static const auto model = loadRobotModel(hollieScene()->robot_urdf, hollieScene()->tool_frame);
  return model;
}
inline std::unique_ptr<SimWorld> makeWorld(std::uint64_t seed = 1, SessionOptions o = {}) {
  return std::make_unique<SimWorld>(hollieModel(), hollieScene(), o, seed);
}
inline FkResult hollieFk(std::span<const double> q) {
  return forwardKinematics(*hollieModel(), hollieScene()->world_from_base, q);
}
// Gives a world a history: episodes of one execute each, to joint targets drawn uniformly
// within [lo, hi] per joint.
inline void playRandomEpisodes(SimWorld& world, int episodes, Rng& rng, std::span<const double> lo,
                               std::span<const double> hi) {
  for (int ep = 0; ep < episodes; ++ep) {
    world.reset({});
    std::vector<double> q(lo.size());
    for (std::size_t j = 0; j < q.size(); ++j) q[j] = rng.uniform(lo[j], hi[j]);
    world.execute(q, TargetKind::kAbsolute);
  }
}

// Lowest z over the elbow, wrist and tool points (links 0-2 sit at or below the shoulder).
inline double lowestPoint(const FkResult& fk) {
  double z = fk.tool.translation().z();
  for (std::size_t i = 3; i < fk.link_frames.size(); ++i)
    z = std::min(z, fk.link_frames[i].translation().z());
  return z;
}

}  // namespace reach::sim::testing
