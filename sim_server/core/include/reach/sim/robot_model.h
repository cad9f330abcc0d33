#pragma once
// Static description of a fixed-base serial-chain robot parsed from URDF (the "model" in
// MuJoCo's model/data split). Shared read-only by all sessions.
#include <memory>
#include <string>
#include <vector>

#include "reach/sim/geometry.h"

namespace reach::sim {

struct LinkDesc {
  std::string name;
  double mass = 0.0;
  Eigen::Isometry3d inertial_origin = Eigen::Isometry3d::Identity();  // COM frame in link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, in the inertial frame
  std::vector<Shape> collisions;                      // in the link frame
  std::vector<Shape> visuals;                         // in the link frame
};

struct JointDesc {
  std::string name;
  // Parent link frame -> this joint's (and its child link's) frame at q = 0.
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, in the child frame
  double lower = 0.0, upper = 0.0;                  // rad; continuous joints get +-pi
  double effort = 0.0;                              // N m
  double velocity = 0.0;                            // rad/s
  double damping = 0.0, friction = 0.0;
};

// links[0] is the fixed base (fixed children merged into it); joints[i] moves links[i + 1].
// Links attached by fixed joints are merged into their parent (mass, inertia, shapes).
struct RobotModel {
  std::string name;
  std::vector<LinkDesc> links;
  std::vector<JointDesc> joints;
  std::string tool_frame;                                         // e.g. "ee"
  Eigen::Isometry3d tool_offset = Eigen::Isometry3d::Identity();  // last link -> tool

  int dof() const { return static_cast<int>(joints.size()); }
};

// Parses a URDF file (urdfdom) into a serial chain. Throws std::runtime_error with a message
// that names the file and the problem (not a chain, unsupported joint type, missing tool).
std::shared_ptr<const RobotModel> loadRobotModel(const std::string& urdf_path,
                                                 const std::string& tool_frame = "ee");
std::shared_ptr<const RobotModel> parseRobotModel(const std::string& urdf_xml,
                                                  const std::string& tool_frame = "ee");

}  // namespace reach::sim
