#include "reach/sim/sim_world.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "bullet_shapes.h"
#include "clutter_bodies.h"
#include "joint_servo.h"
#include "reach/common/observation_layout.h"
#include "reach/common/rng.h"
#include "reach/sim/sim_error.h"
#include "stability_monitor.h"
#include "target_spawn.h"

namespace reach::sim {
namespace {

// Collision groups. The arm's base and first link stand in the table's cut-out, so they
// are kept off the table; the ghost cylinder is not in the world at all.
constexpr int kGroupArm = 1 << 0;
constexpr int kGroupMount = 1 << 1;  // links[0] and links[1]
constexpr int kGroupTable = 1 << 2;
constexpr int kGroupCylinder = 1 << 3;
constexpr int kGroupClutter = 1 << 4;
constexpr int kMountLinks = 2;

enum Role : int { kRoleArm = 1, kRoleMount, kRoleTable, kRoleCylinder, kRoleClutter };

// Where the arm cannot go: contacts with these make a stalled joint hold (contact_stall_s).
bool isObstacle(int role) { return role == kRoleTable || role == kRoleClutter; }

constexpr int kCylinderMask = kGroupArm | kGroupMount | kGroupTable | kGroupClutter;
constexpr double kClutterClearance = 0.03;  // m between the target and any clutter
constexpr double kContactDistance = 1e-3;   // m: a manifold point closer than this touches
constexpr double kMovedDistance = 5e-3;
constexpr double kToppledAngle = 30.0 * std::numbers::pi / 180.0;

[[noreturn]] void invalid(const std::string& what) {
  throw SimError(SimError::Code::kInvalidArgument, what);
}

Eigen::Isometry3d translation(const Eigen::Vector3d& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = t;
  return out;
}

}  // namespace

std::array<double, 12> Observation::flat() const {
  static_assert(kObservationSize == 12);
  std::array<double, 12> out{};
  for (int i = 0; i < kGoalSize; ++i) {
    out[kAchievedGoalOffset + i] = end_effector[i];
    out[kDesiredGoalOffset + i] = target[i];
  }
  for (int i = 0; i < 6 && i < static_cast<int>(q.size()); ++i) out[kJointOffset + i] = q[i];
  return out;
}

SessionOptions resolveOptions(const SceneConfig& scene, const SessionOptions& requested) {
  const PhysicsConfig& p = scene.physics;
  SessionOptions o = requested;
  if (o.physics_rate_hz == 0.0) o.physics_rate_hz = p.rate_hz;
  if (o.timeout_s == 0.0) o.timeout_s = p.timeout_s;
  if (!(o.physics_rate_hz >= p.min_rate_hz && o.physics_rate_hz <= p.max_rate_hz))
    invalid("physics_rate_hz must be in [" + std::to_string(p.min_rate_hz) + ", " +
            std::to_string(p.max_rate_hz) + "] Hz (0 = scene default)");
  if (!(o.timeout_s > 0.0 && o.timeout_s <= p.max_timeout_s))
    invalid("timeout_s must be in (0, " + std::to_string(p.max_timeout_s) +
            "] s (0 = scene default)");
  if (o.default_target_mode == TargetMode::kDefault)
    o.default_target_mode = TargetMode::kWholeTable;
  if (o.default_target_mode == TargetMode::kExplicit)
    invalid("default_target_mode cannot be explicit: an explicit target is given per reset");
  validateRanges(o.appearance.ranges);
  return o;
}

struct SimWorld::Impl {
  std::shared_ptr<const RobotModel> model;
  std::shared_ptr<const SceneConfig> scene;
  SessionOptions options;
  Rng rng;
  double dt = 0.0;
  int max_steps = 0;

  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};

  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::unique_ptr<btMultiBody> arm;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::unique_ptr<JointServo> servo;
  std::unique_ptr<btRigidBody> table;
  std::unique_ptr<btRigidBody> cylinder;  // only with physical_cylinder
  ClutterBodies clutter{world, kGroupClutter, kGroupArm | kGroupCylinder, kRoleClutter};

  // Appearance: its own stream, so that the targets do not depend on it.
  Rng appearance_rng;
  Appearance appearance;
  std::vector<ClutterObject> session_clutter;  // shapes of the session's draw, unplaced
  std::uint64_t frame_seed = 0;
  std::uint64_t frame_index = 0;

  std::vector<Eigen::Vector3d> com;  // per model link: COM in the link frame (Bullet frame origin)
  Eigen::Vector3d tool_in_com = Eigen::Vector3d::Zero();
  Eigen::Isometry3d ghost_pose = Eigen::Isometry3d::Identity();

  // Episode state.
  bool has_reset = false;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  std::vector<double> joint_targets;
  bool near_table = true;  // an arm-table manifold has points: contacts need more iterations
  Contacts contacts;
  std::uint32_t episode_step = 0;
  double sim_time = 0.0;

  // Step-loop scratch (sized once, so the loop does not allocate).
  std::vector<Eigen::Vector3d> tracked;
  StabilityMonitor monitor;
  btAlignedObjectArray<btQuaternion> scratch_rot;
  btAlignedObjectArray<btVector3> scratch_pos;

  Impl(std::shared_ptr<const RobotModel> m, std::shared_ptr<const SceneConfig> s,
       const SessionOptions& o, std::uint64_t seed)
      : model(std::move(m)),
        scene(std::move(s)),
        options(resolveOptions(*scene, o)),
        rng(seed),
        appearance_rng(Rng::derived(seed, kAppearanceStream)),
        appearance(neutralAppearance(*scene)) {
    if (options.appearance.enabled()) {
      appearance = drawAppearance(options.appearance.ranges, *scene, appearance_rng);
      session_clutter = appearance.clutter;
      appearance.clutter.clear();  // placed at the first reset, away from its target
    }
    dt = 1.0 / options.physics_rate_hz;
    max_steps = std::max(1L, std::lround(options.timeout_s * options.physics_rate_hz));
    world.setGravity(btVector3(0, 0, -scene->physics.gravity));
    world.getSolverInfo().m_numIterations = scene->physics.solver_iterations;
    buildArm();
    buildTable();
    if (options.physical_cylinder) buildCylinder();
    joint_targets.assign(model->dof(), 0.0);
    tracked.resize(model->dof() + 2);
    const int window =
        std::max(1, static_cast<int>(std::lround(scene->physics.stable_window_s / dt)));
    monitor.configure(tracked.size(), scene->physics.stable_tolerance_m, window);
  }

  ~Impl() {
    if (servo) servo->detach();
    if (arm) world.removeMultiBody(arm.get());
    for (auto& c : colliders) world.removeCollisionObject(c.get());
    if (table) world.removeRigidBody(table.get());
    if (cylinder) world.removeRigidBody(cylinder.get());
  }

  btMultiBodyLinkCollider* addCollider(int bullet_link, const LinkDesc& link, std::size_t index) {
    btCollisionShape* shape = makeCollisionShape(link.collisions, translation(-com[index]), shapes);
    if (!shape) return nullptr;
    auto col = std::make_unique<btMultiBodyLinkCollider>(arm.get(), bullet_link);
    col->setCollisionShape(shape);
    const bool mount = index < kMountLinks;
    col->setUserIndex(mount ? kRoleMount : kRoleArm);
    world.addCollisionObject(
        col.get(), mount ? kGroupMount : kGroupArm,
        mount ? kGroupCylinder : (kGroupTable | kGroupCylinder | kGroupClutter));
    colliders.push_back(std::move(col));
    return colliders.back().get();
  }

  // Bullet's link frame is the URDF link frame moved to the COM (same orientation); the
  // inertia is the diagonal of the link-frame tensor (Bullet's multibody takes principal
  // moments along the link axes; our primitives are aligned up to the 3 degree axis turn).
  static btVector3 diagonalInertia(const LinkDesc& l) {
    const Eigen::Matrix3d i =
        l.inertial_origin.linear() * l.inertia * l.inertial_origin.linear().transpose();
    const double floor = 1e-8;  // Featherstone needs positive moments
    return btVector3(std::max(i(0, 0), floor), std::max(i(1, 1), floor), std::max(i(2, 2), floor));
  }

  void buildArm() {
    const RobotModel& m = *model;
    const int n = m.dof();
    for (const auto& l : m.links) com.push_back(l.inertial_origin.translation());
    const LinkDesc& base = m.links[0];
    arm = std::make_unique<btMultiBody>(n, std::max(base.mass, 1.0), diagonalInertia(base),
                                        /*fixedBase=*/true, /*canSleep=*/false);
    arm->setBaseWorldTransform(toBt(scene->world_from_base * translation(com[0])));
    for (int i = 0; i < n; ++i) {
      const JointDesc& j = m.joints[i];
      const LinkDesc& link = m.links[i + 1];
      const Eigen::Quaterniond parent_to_this(j.origin.linear().transpose());
      arm->setupRevolute(i, link.mass, diagonalInertia(link), i - 1,
                         btQuaternion(parent_to_this.x(), parent_to_this.y(), parent_to_this.z(),
                                      parent_to_this.w()),
                         toBt(j.axis), toBt(Eigen::Vector3d(j.origin.translation() - com[i])),
                         toBt(com[i + 1]), /*disableParentCollision=*/true);
      // Damping and friction are left to the servo: the motor constraint sets the joint
      // velocity each step, so a viscous term would only be fought by it.
      arm->getLink(i).m_jointDamping = 0;
      arm->getLink(i).m_jointFriction = 0;
    }
    arm->finalizeMultiDof();
    arm->setLinearDamping(0);
    arm->setAngularDamping(0);
    arm->setHasSelfCollision(false);
    arm->setMaxCoordinateVelocity(100);
    world.addMultiBody(arm.get());
    if (auto* c = addCollider(-1, m.links[0], 0)) arm->setBaseCollider(c);
    for (int i = 0; i < n; ++i)
      if (auto* c = addCollider(i, m.links[i + 1], i + 1)) arm->getLink(i).m_collider = c;
    tool_in_com = m.tool_offset.translation() - com.back();
    servo = std::make_unique<JointServo>(*arm, world, m, scene->physics, dt);
    syncArmTransforms();
  }

  void buildTable() {
    const TableConfig& t = scene->table;
    shapes.push_back(std::make_unique<btBoxShape>(toBt(0.5 * t.size)));
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shapes.back().get());
    info.m_startWorldTransform = toBt(translation(t.centre));
    info.m_friction = 0.6;
    table = std::make_unique<btRigidBody>(info);
    table->setUserIndex(kRoleTable);
    world.addRigidBody(table.get(), kGroupTable, kGroupArm | kGroupCylinder);
  }

  void buildCylinder() {
    const CylinderConfig& c = scene->cylinder;
    shapes.push_back(
        std::make_unique<btCylinderShapeZ>(btVector3(c.radius, c.radius, 0.5 * c.length)));
    btVector3 inertia;
    shapes.back()->calculateLocalInertia(c.mass, inertia);
    btRigidBody::btRigidBodyConstructionInfo info(c.mass, nullptr, shapes.back().get(), inertia);
    info.m_friction = 0.6;
    cylinder = std::make_unique<btRigidBody>(info);
    cylinder->setUserIndex(kRoleCylinder);
    cylinder->setActivationState(DISABLE_DEACTIVATION);
    world.addRigidBody(cylinder.get(), kGroupCylinder, kCylinderMask);
  }

  void syncArmTransforms() {
    arm->forwardKinematics(scratch_rot, scratch_pos);
    arm->updateCollisionObjectWorldTransforms(scratch_rot, scratch_pos);
  }

  // World frame of model link l (0 = base) from Bullet's COM frames.
  Eigen::Isometry3d linkFrame(std::size_t l) const {
    const btTransform& t = l == 0 ? arm->getBaseWorldTransform()
                                  : arm->getLink(static_cast<int>(l) - 1).m_cachedWorldTransform;
    return toEigen(t) * translation(-com[l]);
  }
  Eigen::Vector3d toolPoint() const {
    return toEigen(arm->getLink(model->dof() - 1).m_cachedWorldTransform * toBt(tool_in_com));
  }
  Eigen::Isometry3d cylinderPose() const {
    return cylinder ? toEigen(cylinder->getWorldTransform()) : ghost_pose;
  }

  void gatherTracked() {
    const int n = model->dof();
    for (int i = 0; i < n; ++i)
      tracked[i] = toEigen(arm->getLink(i).m_cachedWorldTransform.getOrigin());
    tracked[n] = toolPoint();
    tracked[n + 1] = cylinder ? toEigen(cylinder->getWorldTransform().getOrigin())
                              : Eigen::Vector3d(ghost_pose.translation());
  }

  void placeCylinder(const Eigen::Isometry3d& pose) {
    ghost_pose = pose;
    if (!cylinder) return;
    // Taken out and put back: its broadphase pairs and contact manifolds go, whose order in
    // Bullet's arrays (and so the solver's) would otherwise carry earlier episodes into this.
    world.removeRigidBody(cylinder.get());
    cylinder->setWorldTransform(toBt(ghost_pose));
    cylinder->setInterpolationWorldTransform(cylinder->getWorldTransform());
    cylinder->setLinearVelocity(btVector3(0, 0, 0));
    cylinder->setAngularVelocity(btVector3(0, 0, 0));
    cylinder->setInterpolationLinearVelocity(btVector3(0, 0, 0));
    cylinder->setInterpolationAngularVelocity(btVector3(0, 0, 0));
    cylinder->setPushVelocity(btVector3(0, 0, 0));
    cylinder->setTurnVelocity(btVector3(0, 0, 0));
    cylinder->clearForces();
    // setWorldTransform leaves the world inertia of the last episode's final orientation.
    cylinder->updateInertiaTensor();
    world.addRigidBody(cylinder.get(), kGroupCylinder, kCylinderMask);
  }

  // A new draw (redraw_per_reset) or the session's, and the clutter placed anew clear of the
  // target; from the reset's seed when it has one.
  void redrawAppearance(const ResetSpec& spec, const Eigen::Isometry3d& target_pose) {
    const AppearanceOptions& a = options.appearance;
    if (!a.enabled()) return;
    Rng draw =
        spec.seed ? Rng::derived(*spec.seed, kAppearanceResetStream) : Rng(appearance_rng.next());
    if (a.redraw_per_reset) {
      appearance = drawAppearance(a.ranges, *scene, draw);
    } else {
      appearance.clutter = session_clutter;
    }
    const CylinderConfig& c = scene->cylinder;
    const bool lying = spec.placement == CylinderPlacement::kOnSide;
    const double clearance = (lying ? 0.5 * c.length : c.radius) + kClutterClearance;
    placeClutter(appearance, *scene, target_pose.translation().head<2>(), clearance, draw);
    clutter.rebuild(appearance.clutter);
    frame_seed = draw.next();
    frame_index = 0;
  }

  // The cylinder's pose for a reset: its centre on the table (drawn unless explicit) and,
  // lying on its side, a drawn yaw. Throws before anything is touched.
  Eigen::Isometry3d chooseTarget(const ResetSpec& spec) {
    const TargetMode mode =
        spec.mode == TargetMode::kDefault ? options.default_target_mode : spec.mode;
    std::optional<Rng> seeded;
    if (mode != TargetMode::kExplicit && spec.seed)
      seeded = Rng::derived(*spec.seed, kResetSeedStream);
    Rng& draw = seeded ? *seeded : rng;
    Eigen::Vector3d centre;
    if (mode != TargetMode::kExplicit) {
      centre = drawTarget(mode, *scene, draw);
    } else {
      if (!spec.target) invalid("explicit target mode needs a target");
      const Eigen::Vector3d& t = *spec.target;
      if (!std::isfinite(t.x()) || !std::isfinite(t.y()))
        invalid("explicit target x and y must be finite");
      if (!targetArea(*scene).contains(t.x(), t.y()))
        invalid("explicit target (" + std::to_string(t.x()) + ", " + std::to_string(t.y()) +
                ") is not on the table top");
      centre = {t.x(), t.y(), scene->table.surfaceZ() + 0.5 * scene->cylinder.length};
    }
    Eigen::Isometry3d pose = translation(centre);
    if (spec.placement == CylinderPlacement::kOnSide) {
      const double yaw = draw.uniform(-std::numbers::pi, std::numbers::pi);
      pose.translation().z() = scene->table.surfaceZ() + scene->cylinder.radius;
      pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitX()))
                          .toRotationMatrix();
    }
    return pose;
  }

  void reset(const ResetSpec& spec) {
    const Eigen::Isometry3d new_pose = chooseTarget(spec);  // may throw: nothing touched yet
    for (int i = 0; i < model->dof(); ++i) {
      arm->setJointPos(i, 0.0);
      arm->setJointVel(i, 0.0);
      joint_targets[i] = 0.0;
    }
    servo->reset();
    arm->clearForcesAndTorques();
    arm->clearVelocities();
    arm->clearConstraintForces();
    syncArmTransforms();
    target = new_pose.translation();
    redrawAppearance(spec, new_pose);
    placeCylinder(new_pose);
    // Cached contact points carry warm-start impulses from the previous episode.
    for (int i = 0; i < dispatcher.getNumManifolds(); ++i)
      dispatcher.getManifoldByIndexInternal(i)->clearManifold();
    solver.reset();
    contacts = Contacts{};
    contacts.cylinder_toppled = spec.placement == CylinderPlacement::kOnSide;
    episode_step = 0;
    sim_time = 0.0;
    has_reset = true;
  }

  // Scans the manifolds once: sets near_table, returns whether a point is within
  // kContactDistance (touching).
  bool armTouchesTable() {
    near_table = false;
    bool touching = false;
    for (int i = 0; i < dispatcher.getNumManifolds(); ++i) {
      const btPersistentManifold* m = dispatcher.getManifoldByIndexInternal(i);
      const int a = m->getBody0()->getUserIndex(), b = m->getBody1()->getUserIndex();
      if (!((a == kRoleArm && isObstacle(b)) || (isObstacle(a) && b == kRoleArm))) continue;
      near_table |= m->getNumContacts() > 0;
      for (int k = 0; k < m->getNumContacts(); ++k)
        touching |= m->getContactPoint(k).getDistance() < kContactDistance;
    }
    return touching;
  }

  // Runs until settled or timeout; returns (steps, settled). Free motion needs only the
  // motor rows' residuals solved (free_solver_iterations); contacts get solver_iterations.
  // Every `every` physics steps (0: never) a sample into `out`.
  struct Recording {
    int every = 0;
    std::vector<TrajectorySample>* out = nullptr;
  };

  // Physics steps between trajectory samples for a rate (0: none); throws for a rate outside
  // (0, physics rate] or one that would exceed kMaxTrajectorySamples.
  int samplingInterval(double rate_hz) const {
    if (rate_hz == 0.0) return 0;
    const double physics_hz = 1.0 / dt;
    if (!std::isfinite(rate_hz) || rate_hz < 0.0 || rate_hz > physics_hz)
      invalid("trajectory_rate_hz must be in (0, " + std::to_string(physics_hz) +
              "] (the session's physics rate), got " + std::to_string(rate_hz));
    const int every = std::max(1, static_cast<int>(std::lround(physics_hz / rate_hz)));
    if (max_steps / every + 2 > kMaxTrajectorySamples)
      invalid("trajectory_rate_hz " + std::to_string(rate_hz) + " over a " +
              std::to_string(max_steps * dt) + " s timeout gives more than " +
              std::to_string(kMaxTrajectorySamples) + " samples; ask for a lower rate");
    return every;
  }

  void sample(int step, std::vector<TrajectorySample>& out) const {
    TrajectorySample& s = out.emplace_back();
    s.t = step * dt;
    s.q.resize(model->dof());
    for (int i = 0; i < model->dof(); ++i) s.q[i] = arm->getJointPos(i);
    s.end_effector = toolPoint();
    const Eigen::Isometry3d pose = cylinderPose();
    s.cylinder = pose.translation();
    s.cylinder_axis = pose.linear().col(2);
  }

  std::pair<std::uint32_t, bool> run(const Recording& rec) {
    const PhysicsConfig& p = scene->physics;
    gatherTracked();
    monitor.start(tracked);
    servo->start(joint_targets);
    bool touching = false;
    near_table = true;  // the first step solves as if in contact: nothing is known yet
    if (rec.out) sample(0, *rec.out);
    for (int step = 1; step <= max_steps; ++step) {
      world.getSolverInfo().m_numIterations =
          near_table ? p.solver_iterations : p.free_solver_iterations;
      servo->command(touching);
      world.stepSimulation(dt, 0, dt);
      // The step refreshes the colliders but not the links' cached world transforms.
      arm->forwardKinematics(scratch_rot, scratch_pos);
      touching = armTouchesTable();
      gatherTracked();
      const bool stable = monitor.update(tracked);
      if (rec.out && (stable || step == max_steps || step % rec.every == 0)) sample(step, *rec.out);
      if (stable) return {static_cast<std::uint32_t>(step), true};
    }
    return {static_cast<std::uint32_t>(max_steps), false};
  }

  void detectContacts() {
    world.performDiscreteCollisionDetection();  // the final state, not the last step's start
    contacts.arm_table = contacts.arm_cylinder = contacts.arm_clutter = false;
    for (int i = 0; i < dispatcher.getNumManifolds(); ++i) {
      const btPersistentManifold* m = dispatcher.getManifoldByIndexInternal(i);
      bool touching = false;
      for (int k = 0; k < m->getNumContacts() && !touching; ++k)
        touching = m->getContactPoint(k).getDistance() < kContactDistance;
      if (!touching) continue;
      const int a = m->getBody0()->getUserIndex(), b = m->getBody1()->getUserIndex();
      auto pair = [&](int x, int y) { return (a == x && b == y) || (a == y && b == x); };
      contacts.arm_table |= pair(kRoleArm, kRoleTable);
      contacts.arm_cylinder |= pair(kRoleArm, kRoleCylinder) || pair(kRoleMount, kRoleCylinder);
      contacts.arm_clutter |= pair(kRoleArm, kRoleClutter);
    }
    if (cylinder) {
      const Eigen::Isometry3d pose = cylinderPose();
      contacts.cylinder_moved =
          (pose.translation() - ghost_pose.translation()).norm() > kMovedDistance;
      const double cos_tilt = std::clamp(pose.linear()(2, 2), -1.0, 1.0);
      contacts.cylinder_toppled = std::acos(cos_tilt) > kToppledAngle;
    }
  }

  Observation observe() const {
    Observation o;
    o.end_effector = toolPoint();
    const Eigen::Isometry3d cylinder_pose = cylinderPose();
    o.cylinder = cylinder_pose.translation();
    o.cylinder_axis = cylinder_pose.linear().col(2);
    // A pushed physical cylinder moves the goal with it, so distance == |ee - target| holds.
    o.target = cylinder ? o.cylinder : target;
    o.q.resize(model->dof());
    o.qd.resize(model->dof());
    for (int i = 0; i < model->dof(); ++i) {
      o.q[i] = arm->getJointPos(i);
      o.qd[i] = arm->getJointVel(i);
    }
    o.contacts = contacts;
    o.episode_step = episode_step;
    o.sim_time_s = sim_time;
    return o;
  }
};

SimWorld::SimWorld(std::shared_ptr<const RobotModel> model,
                   std::shared_ptr<const SceneConfig> scene, const SessionOptions& options,
                   std::uint64_t seed) {
  if (!model || !scene) invalid("SimWorld needs a robot model and a scene");
  impl_ = std::make_unique<Impl>(std::move(model), std::move(scene), options, seed);
}

SimWorld::~SimWorld() = default;

Observation SimWorld::reset(const ResetSpec& spec) {
  impl_->reset(spec);
  return impl_->observe();
}

StepResult SimWorld::execute(std::span<const double> targets, TargetKind kind,
                             const ExecuteOptions& options) {
  Impl& w = *impl_;
  const int n = w.model->dof();
  if (!w.has_reset) throw SimError(SimError::Code::kFailedPrecondition, "execute before reset");
  if (static_cast<int>(targets.size()) != n)
    invalid("expected " + std::to_string(n) + " joint targets, got " +
            std::to_string(targets.size()));
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(targets[i])) invalid("joint target " + std::to_string(i) + " is not finite");
  const int every = trajectoryInterval(options.trajectory_rate_hz);

  StepResult r;
  r.applied_targets.resize(n);
  for (int i = 0; i < n; ++i) {
    const JointDesc& j = w.model->joints[i];
    const double wanted =
        kind == TargetKind::kDelta ? w.arm->getJointPos(i) + targets[i] : targets[i];
    const double applied = std::clamp(wanted, j.lower, j.upper);
    if (applied != wanted) r.clamped_joints.push_back(i);
    r.applied_targets[i] = applied;
    w.joint_targets[i] = applied;
  }
  if (every > 0) r.trajectory.reserve(w.max_steps / every + 2);
  const Impl::Recording rec{every, every > 0 ? &r.trajectory : nullptr};
  ++w.episode_step;
  const auto [steps, settled] = w.run(rec);
  r.physics_steps = steps;
  r.settled = settled;
  r.sim_time_s = steps * w.dt;
  w.sim_time += r.sim_time_s;
  w.detectContacts();
  r.observation = w.observe();
  r.distance = (r.observation.end_effector - r.observation.target).norm();
  return r;
}

Observation SimWorld::observe() const { return impl_->observe(); }

int SimWorld::trajectoryInterval(double rate_hz) const { return impl_->samplingInterval(rate_hz); }

void SimWorld::visualShapes(std::vector<PosedShape>& out, bool with_target) const {
  const Impl& w = *impl_;
  const Appearance& a = w.appearance;
  std::size_t count = (with_target ? 2 : 1) + a.clutter.size();  // table, cylinder, clutter
  for (const auto& l : w.model->links) count += l.visuals.size();
  out.resize(count);
  std::size_t k = 0;
  for (std::size_t l = 0; l < w.model->links.size(); ++l) {
    const Eigen::Isometry3d frame = w.linkFrame(l);
    for (const Shape& s : w.model->links[l].visuals) {
      out[k].shape = s;
      if (a.arm_value != 1.0f) out[k].shape.rgba = shiftHsv(s.rgba, 0.0, 1.0, a.arm_value);
      out[k++].pose = frame * s.origin;
    }
  }
  const TableConfig& t = w.scene->table;
  out[k].shape = Shape{};
  out[k].shape.type = Shape::Type::kBox;
  out[k].shape.size = t.size;
  out[k].shape.rgba = a.table_rgba;
  out[k].shape.texture = a.table_texture;
  out[k++].pose = translation(t.centre);
  for (const ClutterObject& o : a.clutter) {
    out[k].shape = o.shape;
    out[k++].pose = o.pose;
  }
  if (!with_target) return;
  const CylinderConfig& c = w.scene->cylinder;
  out[k].shape = Shape{};
  out[k].shape.type = Shape::Type::kCylinder;
  out[k].shape.size = Eigen::Vector3d(c.radius, c.length, 0.0);
  out[k].shape.rgba = a.cylinder_rgba;
  out[k].pose = w.cylinderPose();
}

const Appearance& SimWorld::appearance() const { return impl_->appearance; }

std::uint64_t SimWorld::nextFrameSeed() {
  return Rng::derived(impl_->frame_seed, impl_->frame_index++).next();
}

bool SimWorld::hasReset() const { return impl_->has_reset; }
const SessionOptions& SimWorld::options() const { return impl_->options; }
const RobotModel& SimWorld::model() const { return *impl_->model; }
const SceneConfig& SimWorld::scene() const { return *impl_->scene; }

}  // namespace reach::sim
