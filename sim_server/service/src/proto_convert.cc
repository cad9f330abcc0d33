#include "proto_convert.h"

#include "appearance_convert.h"
#include "reach/common/action_space.h"
#include "reach/common/observation_layout.h"
#include "reach/common/version.h"

namespace reach::service {
namespace {

void fillJoints(const sim::RobotModel& model, v1::Spec* spec) {
  for (const auto& j : model.joints) {
    auto* js = spec->add_joints();
    js->set_name(j.name);
    js->set_lower(j.lower);
    js->set_upper(j.upper);
    js->set_max_effort(j.effort);
    js->set_max_velocity(j.velocity);
    toProto(j.axis, js->mutable_axis());
  }
}

void fillActionSpaces(v1::Spec* spec) {
  for (const auto& space : namedActionSpaces()) {
    auto* as = spec->add_action_spaces();
    as->set_name(space.name);
    as->set_description(space.description);
    for (double v : space.low) as->add_low(v);
    for (double v : space.high) as->add_high(v);
    for (int j : space.activeJoints()) as->add_active_joints(static_cast<unsigned>(j));
  }
}

void fillCamera(const sim::SceneConfig& scene, v1::CameraDefaults* cam) {
  cam->set_width(static_cast<unsigned>(scene.camera.width));
  cam->set_height(static_cast<unsigned>(scene.camera.height));
  cam->set_fov_y_rad(scene.camera.fov_y);
  toProto(scene.camera.eye, cam->mutable_eye());
  toProto(scene.camera.look_at, cam->mutable_look_at());
  toProto(scene.camera.up, cam->mutable_up());
  cam->set_max_width(static_cast<unsigned>(scene.max_camera_width));
  cam->set_max_height(static_cast<unsigned>(scene.max_camera_height));
}

void fillPhysics(const sim::PhysicsConfig& p, v1::PhysicsSpec* out) {
  out->set_rate_hz(p.rate_hz);
  out->set_timeout_s(p.timeout_s);
  out->set_stable_tolerance_m(p.stable_tolerance_m);
  out->set_stable_window_s(p.stable_window_s);
  out->set_gravity(p.gravity);
  out->set_velocity_limits(p.enforce_velocity_limits);
  out->set_min_rate_hz(p.min_rate_hz);
  out->set_max_rate_hz(p.max_rate_hz);
  out->set_max_timeout_s(p.max_timeout_s);
}

void fillTable(const sim::SceneConfig& scene, v1::TableSpec* out) {
  const auto& t = scene.table;
  out->set_surface_z(t.surfaceZ());
  toProto(t.centre - 0.5 * t.size, out->mutable_min_corner());
  toProto(t.centre + 0.5 * t.size, out->mutable_max_corner());
  out->set_target_z(scene.spawn.target_z);
  out->set_cylinder_radius(scene.cylinder.radius);
  out->set_cylinder_length(scene.cylinder.length);
  const auto& c = scene.spawn.base_centre;
  toProto(Eigen::Vector3d(c.x(), c.y(), t.surfaceZ()), out->mutable_base_exclusion_centre());
  out->set_base_exclusion_radius(scene.spawn.base_radius);
}

}  // namespace

void toProto(const Eigen::Vector3d& in, v1::Vec3* out) {
  out->set_x(in.x());
  out->set_y(in.y());
  out->set_z(in.z());
}

Eigen::Vector3d fromProto(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

v1::TargetMode toProto(sim::TargetMode mode) {
  switch (mode) {
    case sim::TargetMode::kDefault:
      return v1::TARGET_MODE_UNSPECIFIED;
    case sim::TargetMode::kWholeTable:
      return v1::TARGET_MODE_WHOLE_TABLE;
    case sim::TargetMode::kHalfTable:
      return v1::TARGET_MODE_HALF_TABLE;
    case sim::TargetMode::kFixed:
      return v1::TARGET_MODE_FIXED;
    case sim::TargetMode::kExplicit:
      return v1::TARGET_MODE_EXPLICIT;
  }
  return v1::TARGET_MODE_UNSPECIFIED;
}

void fillSpec(const sim::RobotModel& model, const sim::SceneConfig& scene, const SpecLimits& limits,
              v1::Spec* spec) {
  spec->set_robot_name(model.name);
  fillJoints(model, spec);
  fillActionSpaces(spec);
  for (auto name : kObservationLayout) spec->add_observation_layout(std::string(name));
  fillCamera(scene, spec->mutable_camera());
  fillPhysics(scene.physics, spec->mutable_physics());
  fillTable(scene, spec->mutable_table());
  spec->set_server_version(kVersion);
  spec->set_max_sessions(static_cast<unsigned>(limits.max_sessions));
  spec->set_session_idle_timeout_s(limits.idle_timeout_s);
  spec->set_max_batch_items(static_cast<unsigned>(limits.max_batch_items));
  toProto(Eigen::Vector3d(scene.world_from_base.translation()),
          spec->mutable_robot_base_position());
  const Eigen::Matrix3d r = scene.world_from_base.linear();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) spec->add_robot_base_rotation(r(i, j));
}

void toProto(const sim::Observation& in, v1::Observation* out) {
  toProto(in.end_effector, out->mutable_end_effector());
  toProto(in.target, out->mutable_target());
  toProto(in.cylinder, out->mutable_cylinder());
  toProto(in.cylinder_axis, out->mutable_cylinder_axis());
  out->mutable_joint_positions()->Assign(in.q.begin(), in.q.end());
  out->mutable_joint_velocities()->Assign(in.qd.begin(), in.qd.end());
  auto* c = out->mutable_contacts();
  c->set_arm_table(in.contacts.arm_table);
  c->set_arm_cylinder(in.contacts.arm_cylinder);
  c->set_cylinder_moved(in.contacts.cylinder_moved);
  c->set_cylinder_toppled(in.contacts.cylinder_toppled);
  c->set_arm_clutter(in.contacts.arm_clutter);
  const auto flat = in.flat();
  out->mutable_flat()->Assign(flat.begin(), flat.end());
  out->set_episode_step(in.episode_step);
  out->set_sim_time_s(in.sim_time_s);
}

void toProto(const sim::StepResult& in, v1::StepResult* out) {
  toProto(in.observation, out->mutable_observation());
  out->set_distance(in.distance);
  out->set_settled(in.settled);
  out->set_sim_time_s(in.sim_time_s);
  out->set_physics_steps(in.physics_steps);
  for (int j : in.clamped_joints) out->add_clamped_joints(static_cast<unsigned>(j));
  out->mutable_applied_targets()->Assign(in.applied_targets.begin(), in.applied_targets.end());
  for (const sim::TrajectorySample& s : in.trajectory) {
    v1::TrajectorySample* o = out->add_trajectory();
    o->set_t(s.t);
    o->mutable_joint_positions()->Assign(s.q.begin(), s.q.end());
    toProto(s.end_effector, o->mutable_end_effector());
    toProto(s.cylinder, o->mutable_cylinder());
    toProto(s.cylinder_axis, o->mutable_cylinder_axis());
  }
}

void toProto(const sim::SessionOptions& in, v1::SessionOptions* out) {
  out->set_physics_rate_hz(in.physics_rate_hz);
  out->set_timeout_s(in.timeout_s);
  out->set_physical_cylinder(in.physical_cylinder);
  out->set_default_target_mode(toProto(in.default_target_mode));
  if (in.appearance.enabled()) toProto(in.appearance, out->mutable_appearance());
}

}  // namespace reach::service
