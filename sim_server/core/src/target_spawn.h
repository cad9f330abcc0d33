#pragma once
// Where a new target cylinder goes at reset: the paper's spawn rules on the table top.
#include <Eigen/Core>

#include "reach/common/rng.h"
#include "reach/sim/scene_config.h"
#include "reach/sim/sim_world.h"

namespace reach::sim {

// mode is kWholeTable, kHalfTable or kFixed; z is the resting height spawn.target_z.
Eigen::Vector3d drawTarget(TargetMode mode, const SceneConfig& scene, Rng& rng);

}  // namespace reach::sim
