#include "joint_servo.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace reach::sim {

JointServo::JointServo(btMultiBody& arm, btMultiBodyDynamicsWorld& world, const RobotModel& model,
                       const PhysicsConfig& physics, double dt)
    : arm_(arm),
      world_(world),
      physics_(physics),
      dof_(model.dof()),
      dt_(dt),
      stall_steps_(std::max(1, static_cast<int>(std::lround(physics.contact_stall_s / dt)))) {
  if (dof_ > kMaxDof) throw std::runtime_error("JointServo supports at most 6 joints");
  for (int i = 0; i < dof_; ++i) {
    const JointDesc& j = model.joints[i];
    max_speed_.push_back(physics.enforce_velocity_limits ? j.velocity : physics.max_joint_speed);
    effort_.push_back(j.effort);
    motors_.push_back(std::make_unique<btMultiBodyJointMotor>(&arm_, i, 0.0, j.effort * dt));
    world_.addMultiBodyConstraint(motors_.back().get());
  }
  targets_.assign(dof_, 0.0);
  hold_.assign(dof_, 0.0);
  commanded_.assign(dof_, 0.0);
  mass_.setZero();
  accel_.setZero();
}

void JointServo::detach() {
  for (auto& m : motors_) world_.removeMultiBodyConstraint(m.get());
  motors_.clear();
}

void JointServo::reset() {
  std::fill(targets_.begin(), targets_.end(), 0.0);
  std::fill(commanded_.begin(), commanded_.end(), 0.0);
  for (auto& m : motors_) m->setVelocityTarget(0.0);
  holding_ = false;
}

void JointServo::start(std::span<const double> targets) {
  std::copy(targets.begin(), targets.end(), targets_.begin());
  holding_ = false;
  steps_without_progress_ = 0;
  best_error_ = std::numeric_limits<double>::infinity();
}

// A servo pressing into the rigid table cannot reach its target; left alone, its joints
// keep pushing at full effort, one overpowers another through the contact and the arm
// creeps or chatters until the timeout. So, in contact, once the summed error has not
// dropped by contact_stall_progress for contact_stall_s, every joint holds its position.
void JointServo::updateStall(bool touching) {
  if (holding_) return;
  double error = 0.0;
  for (int i = 0; i < dof_; ++i) error += std::abs(targets_[i] - arm_.getJointPos(i));
  if (error < best_error_ - physics_.contact_stall_progress) {
    best_error_ = error;
    steps_without_progress_ = 0;
    return;
  }
  if (++steps_without_progress_ < stall_steps_ || !touching) return;
  holding_ = true;
  for (int i = 0; i < dof_; ++i) hold_[i] = arm_.getJointPos(i);
}

// Accelerating toward the wanted speed is limited to max_joint_acceleration (from the
// measured speed, or from rest when the joint moves the other way); braking is not, so a
// joint that an impact knocks backwards is caught at once instead of being followed.
double JointServo::rampedSpeed(int joint, double wanted) const {
  const double dv = physics_.max_joint_acceleration * dt_;
  const double current = arm_.getJointVel(joint);
  if (wanted > current) return std::min(wanted, std::max(current, 0.0) + dv);
  return std::max(wanted, std::min(current, 0.0) - dv);
}

void JointServo::command(bool touching) {
  updateStall(touching);
  for (int i = 0; i < dof_; ++i) {
    const double goal = holding_ ? hold_[i] : targets_[i];
    const double wanted = std::clamp(physics_.servo_gain * (goal - arm_.getJointPos(i)),
                                     -max_speed_[i], max_speed_[i]);
    commanded_[i] = rampedSpeed(i, wanted);
    motors_[i]->setVelocityTarget(static_cast<btScalar>(commanded_[i]));
  }
  if (physics_.servo_feed_forward) applyFeedForward();
}

// M_ij = sum over links k >= max(i, j) of m_k Jv_ki . Jv_kj + a_i . I_k a_j, with
// Jv_ki = a_i x (c_k - p_i): Bullet's own COM frames, masses and principal inertias.
void JointServo::massMatrix() {
  for (int i = 0; i < dof_; ++i) {
    const btMultibodyLink& link = arm_.getLink(i);
    const btTransform& t = link.m_cachedWorldTransform;
    axis_[i] = t.getBasis() * link.getAxisTop(0);
    pivot_[i] = t * (-link.m_dVector);
  }
  mass_.setZero();
  for (int k = 0; k < dof_; ++k) {
    const btMultibodyLink& link = arm_.getLink(k);
    const btTransform& t = link.m_cachedWorldTransform;
    const btMatrix3x3 inertia = t.getBasis().scaled(link.m_inertiaLocal) * t.getBasis().transpose();
    for (int i = 0; i <= k; ++i) {
      const btVector3 jv_i = axis_[i].cross(t.getOrigin() - pivot_[i]);
      const btVector3 ia_i = inertia * axis_[i];
      for (int j = 0; j <= i; ++j) {
        const btVector3 jv_j = axis_[j].cross(t.getOrigin() - pivot_[j]);
        mass_(i, j) += link.m_mass * jv_i.dot(jv_j) + ia_i.dot(axis_[j]);
      }
    }
  }
  mass_.triangularView<Eigen::StrictlyUpper>() = mass_.transpose();
}

// tau = M (v_cmd - v) / dt + g(q): the torque that makes the unconstrained step land on the
// commanded speeds (Coriolis terms are left to the motors), clamped to the effort limit.
// Gravity: tau_i = -a_i . sum_{k>=i} (c_k - p_i) x m_k g, accumulated from the tip down.
void JointServo::applyFeedForward() {
  massMatrix();
  for (int i = 0; i < dof_; ++i) accel_[i] = (commanded_[i] - arm_.getJointVel(i)) / dt_;
  const auto inertial = (mass_.topLeftCorner(dof_, dof_) * accel_.head(dof_)).eval();
  const btVector3 g(0, 0, static_cast<btScalar>(-physics_.gravity));
  btVector3 weight(0, 0, 0), moment(0, 0, 0);  // sum m g and sum c x m g over the links
  for (int i = dof_ - 1; i >= 0; --i) {
    const btMultibodyLink& link = arm_.getLink(i);
    const btVector3 w = link.m_mass * g;
    weight += w;
    moment += link.m_cachedWorldTransform.getOrigin().cross(w);
    const double gravity = -axis_[i].dot(moment - pivot_[i].cross(weight));
    const double tau = std::clamp(inertial[i] + gravity, -effort_[i], effort_[i]);
    arm_.addJointTorque(i, static_cast<btScalar>(tau));
  }
}

}  // namespace reach::sim
