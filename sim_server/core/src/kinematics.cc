#include "reach/sim/kinematics.h"

#include <stdexcept>

namespace reach::sim {

FkResult forwardKinematics(const RobotModel& model, const Eigen::Isometry3d& world_from_base,
                           std::span<const double> q) {
  if (static_cast<int>(q.size()) != model.dof())
    throw std::invalid_argument("forwardKinematics: expected " + std::to_string(model.dof()) +
                                " joint values, got " + std::to_string(q.size()));
  FkResult fk;
  fk.link_frames.reserve(model.links.size());
  fk.link_frames.push_back(world_from_base);
  for (int i = 0; i < model.dof(); ++i) {
    const JointDesc& j = model.joints[i];
    const Eigen::Isometry3d rotation(Eigen::AngleAxisd(q[i], j.axis));
    fk.link_frames.push_back(fk.link_frames.back() * j.origin * rotation);
  }
  fk.tool = fk.link_frames.back() * model.tool_offset;
  return fk;
}

}  // namespace reach::sim
