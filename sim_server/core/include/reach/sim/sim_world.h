#pragma once
// One session's world (the "data" in MuJoCo's model/data split): its own
// btMultiBodyDynamicsWorld with the arm, the table and the target cylinder, its RNG and its
// episode state. Not thread-safe: the caller serialises access to one world; distinct
// worlds may be used from distinct threads at the same time.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "reach/sim/appearance.h"
#include "reach/sim/geometry.h"
#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"

namespace reach::sim {

enum class TargetMode { kDefault, kWholeTable, kHalfTable, kFixed, kExplicit };
enum class TargetKind { kAbsolute, kDelta };
// How the target cylinder stands at reset: on its base, or lying on its side (axis
// horizontal, centre one radius above the table, a yaw drawn with the target).
enum class CylinderPlacement { kUpright, kOnSide };

struct SessionOptions {
  double physics_rate_hz = 0.0;  // 0: scene default
  double timeout_s = 0.0;        // 0: scene default
  bool physical_cylinder = false;
  TargetMode default_target_mode = TargetMode::kWholeTable;
  AppearanceOptions appearance;  // off by default: frames as they always were
};

struct Contacts {
  bool arm_table = false;
  bool arm_cylinder = false;
  bool cylinder_moved = false;    // > 5 mm from where it was placed at reset
  bool cylinder_toppled = false;  // axis > 30 deg from vertical
  bool arm_clutter = false;       // an arm link touches a clutter object
};

struct Observation {
  Eigen::Vector3d end_effector = Eigen::Vector3d::Zero();
  Eigen::Vector3d target = Eigen::Vector3d::Zero();          // desired goal
  Eigen::Vector3d cylinder = Eigen::Vector3d::Zero();        // where the cylinder body is
  Eigen::Vector3d cylinder_axis = Eigen::Vector3d::UnitZ();  // its axis (unit; +z upright)
  std::vector<double> q, qd;
  Contacts contacts;
  std::uint32_t episode_step = 0;
  double sim_time_s = 0.0;
  std::array<double, 12> flat() const;  // reach::kObservationLayout order
};

// The arm as the physics had it at one instant of an execute (for playback).
struct TrajectorySample {
  double t = 0.0;  // simulated seconds since the execute began
  std::vector<double> q;
  Eigen::Vector3d end_effector = Eigen::Vector3d::Zero();
  Eigen::Vector3d cylinder = Eigen::Vector3d::Zero();  // moves when the arm pushes it
  Eigen::Vector3d cylinder_axis = Eigen::Vector3d::UnitZ();
};

// At most this many samples per execute: a reply stays small whatever rate is asked for.
inline constexpr int kMaxTrajectorySamples = 2048;

struct StepResult {
  Observation observation;
  double distance = 0.0;
  bool settled = false;
  double sim_time_s = 0.0;  // simulated during this execute
  std::uint32_t physics_steps = 0;
  std::vector<int> clamped_joints;
  std::vector<double> applied_targets;
  // With ExecuteOptions::trajectory_rate_hz: the start, every 1/rate of simulated time, and
  // the final state.
  std::vector<TrajectorySample> trajectory;
};

struct ExecuteOptions {
  // 0: no trajectory. Otherwise in (0, physics rate]; rate * timeout must stay below
  // kMaxTrajectorySamples.
  double trajectory_rate_hz = 0.0;
};

struct ResetSpec {
  TargetMode mode = TargetMode::kDefault;
  std::optional<Eigen::Vector3d> target;  // required for kExplicit (z ignored: rests on table)
  // Set: a drawn target comes from Rng::derived(*seed, kResetSeedStream) and the session's
  // own stream is left untouched, so the target depends on the seed alone.
  std::optional<std::uint64_t> seed = std::nullopt;
  // kOnSide draws the yaw from the same stream as the target (the reset seed's when set); an
  // upright cylinder draws nothing, so upright episodes keep their streams.
  CylinderPlacement placement = CylinderPlacement::kUpright;
};

// The stream of Rng::derived that a seeded reset draws its target from.
inline constexpr std::uint64_t kResetSeedStream = 7;
// The streams of the appearance: the session's (its seed) and a seeded reset's. Neither is
// the target's, so turning randomisation on leaves every episode's target where it was.
inline constexpr std::uint64_t kAppearanceStream = 11;
inline constexpr std::uint64_t kAppearanceResetStream = 13;

class SimWorld {
 public:
  // Throws SimError(kInvalidArgument) for options outside the scene's physics limits.
  SimWorld(std::shared_ptr<const RobotModel> model, std::shared_ptr<const SceneConfig> scene,
           const SessionOptions& options, std::uint64_t seed);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  // Arm to q = 0 at rest; new target (drawn by the session RNG, or by the reset seed's, unless
  // explicit).
  // kInvalidArgument: explicit target missing, non-finite or off the table.
  Observation reset(const ResetSpec& spec);
  // kFailedPrecondition before the first reset; kInvalidArgument for a wrong count or a
  // non-finite value or a trajectory rate outside its bounds. Out-of-limit targets are
  // clamped and reported.
  StepResult execute(std::span<const double> targets, TargetKind kind,
                     const ExecuteOptions& options = {});
  Observation observe() const;
  // Physics steps between trajectory samples at rate_hz (0 for no trajectory). Throws
  // SimError(kInvalidArgument) for a rate outside (0, physics rate] or one that gives more
  // than kMaxTrajectorySamples over the timeout; lets a batch check every item before any runs.
  int trajectoryInterval(double rate_hz) const;
  // Every visual (arm links, table and, unless with_target is false, the target cylinder) at
  // its current world pose.
  // Drawn in the appearance's colours, with its clutter.
  void visualShapes(std::vector<PosedShape>& out, bool with_target = true) const;
  // The current appearance draw (the scene's own look when randomisation is off).
  const Appearance& appearance() const;
  // The sensor-noise seed of the episode's next frame: the k-th frame after a reset gets the
  // same seed whatever came before (from the reset's seed when it has one).
  std::uint64_t nextFrameSeed();

  bool hasReset() const;
  const SessionOptions& options() const;  // with defaults resolved
  const RobotModel& model() const;
  const SceneConfig& scene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Maps the RNG-free parts of options onto the scene defaults and validates them; throws
// SimError(kInvalidArgument) with what to fix.
SessionOptions resolveOptions(const SceneConfig& scene, const SessionOptions& requested);

}  // namespace reach::sim
