#pragma once
// The arm's position servo: per joint a Bullet velocity motor (max impulse = effort * dt)
// commanded to gain * error, plus feed-forward torques (gravity and the mass matrix times
// the commanded acceleration) so the motor rows only correct small residuals and a few
// solver iterations track the command. On contact with the table the servo stalls: once
// the summed joint error has not improved for a while, every joint holds where it is.
// The speed clamp is the URDF velocity only with enforce_velocity_limits: the original's
// Gazebo PID effort controller did not enforce the facts' 1 rad/s limits either.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>

#include <Eigen/Core>
#include <memory>
#include <span>
#include <vector>

#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"

namespace reach::sim {

class JointServo {
 public:
  static constexpr int kMaxDof = 6;

  // Adds one motor per joint of `arm` to `world`; detach() must run before either dies.
  JointServo(btMultiBody& arm, btMultiBodyDynamicsWorld& world, const RobotModel& model,
             const PhysicsConfig& physics, double dt);
  void detach();

  // At reset: the arm is at rest.
  void reset();
  // At the start of an execute, with the new joint targets.
  void start(std::span<const double> targets);
  // Before each physics step; `touching` is whether the arm touched the table after the
  // previous step. Link transforms must be current (forwardKinematics).
  void command(bool touching);
  bool holding() const { return holding_; }

 private:
  void updateStall(bool touching);
  double rampedSpeed(int joint, double wanted) const;
  void massMatrix();
  void applyFeedForward();

  btMultiBody& arm_;
  btMultiBodyDynamicsWorld& world_;
  const PhysicsConfig& physics_;
  const int dof_;
  const double dt_;
  const int stall_steps_;
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors_;
  std::vector<double> max_speed_, effort_;

  std::vector<double> targets_, hold_, commanded_;
  bool holding_ = false;
  double best_error_ = 0.0;
  int steps_without_progress_ = 0;

  Eigen::Matrix<double, kMaxDof, kMaxDof> mass_;
  Eigen::Matrix<double, kMaxDof, 1> accel_;
  btVector3 axis_[kMaxDof], pivot_[kMaxDof];
};

}  // namespace reach::sim
