#pragma once
// Field-by-field translation between reach.v1 messages and reach::sim types. No checks:
// requests are validated (request_validation.h) before they are converted.
#include <cstddef>

#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"
#include "reach/sim/sim_world.h"
#include "reach/v1/reach.pb.h"

namespace reach::service {

struct SpecLimits {
  std::size_t max_sessions = 0;
  double idle_timeout_s = 0.0;
  std::size_t max_batch_items = 0;
};

void fillSpec(const sim::RobotModel& model, const sim::SceneConfig& scene, const SpecLimits& limits,
              v1::Spec* spec);
void toProto(const sim::Observation& in, v1::Observation* out);
void toProto(const sim::StepResult& in, v1::StepResult* out);
void toProto(const sim::SessionOptions& in, v1::SessionOptions* out);
void toProto(const Eigen::Vector3d& in, v1::Vec3* out);
Eigen::Vector3d fromProto(const v1::Vec3& v);
v1::TargetMode toProto(sim::TargetMode mode);

}  // namespace reach::service
