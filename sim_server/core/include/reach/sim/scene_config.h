#pragma once
// The task scene: where the robot stands, the table, the target cylinder, the spawn rules,
// physics and camera defaults. Loaded from YAML (robots/hollie/scene.yaml).
#include <memory>
#include <string>

#include "reach/common/camera.h"
#include "reach/sim/geometry.h"

namespace reach::sim {

struct TableConfig {
  Eigen::Vector3d centre{0.02, -0.02, 1.0375};  // of the top box
  Eigen::Vector3d size{1.3, 1.3, 0.05};         // full extents
  Eigen::Vector4f rgba{0.55f, 0.40f, 0.25f, 1.0f};
  double surfaceZ() const { return centre.z() + 0.5 * size.z(); }
};

struct CylinderConfig {
  double radius = 0.0275;
  double length = 0.115;
  double mass = 0.1;
  Eigen::Vector4f rgba{0.0f, 0.0f, 1.0f, 1.0f};
};

struct SpawnConfig {
  // "whole table"
  double x_min = -0.44, x_max = 0.48, y_min = -0.48, y_max = 0.44;
  Eigen::Vector2d base_centre{0.017, 0.4};
  double base_radius = 0.2;
  // "half table": y in [half_y_min, half_y_max], distance to base in [r_min, r_max]
  double half_y_min = 0.0, half_y_max = 0.44, half_r_min = 0.2, half_r_max = 0.46;
  Eigen::Vector3d fixed{0.45, 0.40, 1.12};
  double target_z = 1.12;
};

struct PhysicsConfig {
  double rate_hz = 240.0;
  double timeout_s = 5.0;
  double gravity = 9.81;
  double stable_tolerance_m = 0.001;
  double stable_window_s = 0.1;
  // Position servo: commanded joint velocity = clamp(gain * error, +-max_speed), enforced
  // by Bullet motor constraints limited to the joint's effort, with gravity and inertia
  // feed-forward torques (servo_feed_forward) so that few solver iterations track it.
  double servo_gain = 60.0;       // 1/s
  double max_joint_speed = 20.0;  // rad/s, used when URDF limits are not enforced
  bool enforce_velocity_limits = false;
  double max_joint_acceleration = 300.0;  // rad/s^2, ramp on the commanded speed
  bool servo_feed_forward = true;
  int solver_iterations = 10;      // Bullet constraint solver, while the arm is near the table
  int free_solver_iterations = 3;  // ... and while no arm-table contact point exists
  // In contact with the table, once the summed joint error has not dropped by
  // contact_stall_progress (rad) for contact_stall_s, every joint holds where it is.
  double contact_stall_s = 0.05;
  double contact_stall_progress = 1e-3;
  double min_rate_hz = 60.0, max_rate_hz = 2000.0, max_timeout_s = 30.0;
};

struct SceneConfig {
  std::string robot_urdf;  // absolute path (resolved relative to the YAML file)
  std::string tool_frame = "ee";
  Eigen::Isometry3d world_from_base = Eigen::Isometry3d::Identity();
  TableConfig table;
  CylinderConfig cylinder;
  SpawnConfig spawn;
  PhysicsConfig physics;
  CameraParams camera;  // default top view
  int max_camera_width = 1024, max_camera_height = 1024;
};

// Where a target cylinder's centre may stand with the whole cylinder on the table top; the
// one rule for explicit targets (the core enforces it, the service reports it).
struct TargetArea {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  bool contains(double x, double y) const {
    return x >= x_min && x <= x_max && y >= y_min && y <= y_max;
  }
};
TargetArea targetArea(const SceneConfig& scene);

// Throws std::runtime_error naming the file and the offending key.
std::shared_ptr<const SceneConfig> loadSceneConfig(const std::string& yaml_path);

// <robots>/hollie/scene.yaml, where <robots> is $REACH_ROBOTS_DIR if set, else the source
// tree's robots/ folder (compiled in), so installed and container layouts can relocate it.
std::string defaultSceneFile();

}  // namespace reach::sim
