#pragma once
// Forward kinematics on a RobotModel, independent of Bullet (tests compare the two).
#include <span>
#include <vector>

#include "reach/sim/robot_model.h"

namespace reach::sim {

struct FkResult {
  std::vector<Eigen::Isometry3d> link_frames;  // world pose of every link, links[0] = base
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
};

FkResult forwardKinematics(const RobotModel& model, const Eigen::Isometry3d& world_from_base,
                           std::span<const double> q);

}  // namespace reach::sim
