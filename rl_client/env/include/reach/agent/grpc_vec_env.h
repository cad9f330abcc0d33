#pragma once
// The Reach task over gRPC as a VecGoalEnv: one reach-server session per environment,
// spread over one or more servers (a dns:/// name counts as each of its addresses); every
// reset and step is one BatchStep call per server, the servers called in parallel. Survives
// server restarts: the sessions are recreated (on the remaining servers, or on addresses the
// names gained meanwhile, if one stays gone) and the episodes that were in flight are
// reported as dropped. gRPC stays behind the pimpl.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "reach/agent/grpc_env_config.h"
#include "reach/common/action_space.h"
#include "reach/rl/env.h"
#include "reach/vision/frame.h"

namespace reach::agent {

class GrpcVecEnv final : public rl::VecGoalEnv {
 public:
  // Connects and creates the sessions; throws std::runtime_error if that fails within the
  // give-up time, std::invalid_argument for a bad config.
  explicit GrpcVecEnv(GrpcEnvConfig config);
  ~GrpcVecEnv() override;  // closes the sessions (best effort)

  rl::EnvSpec spec() const override;
  int numEnvs() const override;
  // seeds[i], when set, fixes the target of env i's episode: the server draws it from that
  // seed (ResetRequest.seed) with the target mode's rule, whatever the session's history.
  // Unset: a seed derived from (config seed, env index, episode count). An env whose
  // last step already reset it (fold_resets) answers from that step without a call and
  // without the caller's seed.
  void reset(std::span<const std::uint8_t> mask,
             std::span<const std::optional<std::uint64_t>> seeds,
             rl::GoalObservationBatch& out) override;
  // A dropped environment (its server failed) did not step: its column holds a fresh
  // reset observation, truncated is set and dropped() marks it, so the caller resets it
  // and must not store the transition.
  void step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) override;
  void setRewardFunction(const rl::RewardFunction& reward) override;
  const rl::RewardFunction& rewardFunction() const override;
  // The resets folded into the next step() start from these seeds (without: from the config
  // seed, the env index and the episode count).
  void setNextResetSeeds(std::span<const std::uint64_t> seeds) override;

  // Per env, from the last step(): 1 if that env's episode was dropped.
  std::span<const std::uint8_t> dropped() const;
  // Explicit targets for the next resets, taken in order (by env index within one reset
  // call) until used up; then target_mode again. For evaluation on a fixed set of targets.
  void setTargets(std::vector<Target> targets);
  std::size_t pendingTargets() const;
  // From the server's Spec; nullopt if it gave none.
  std::optional<BaseExclusion> baseExclusion() const;
  // The target of each env's current episode.
  std::span<const Target> episodeTargets() const;
  // The server (index into serverAddresses()) each env's session lives on now.
  std::span<const int> envServers() const;
  // One address per server: config.servers with each dns:/// name replaced by its
  // addresses (sorted), then addresses such names gained during recoveries.
  std::vector<std::string> serverAddresses() const;
  const ActionSpace& actionSpace() const;
  const GrpcEnvStats& stats() const;
  // With config.frames: the top-view frame that env i's current episode began with (as
  // the server rendered it with the reset, arm at its initial pose). Throws std::logic_error
  // when frames are off.
  const vision::Frame& frame(int i) const;
  // With config.trajectory_rate_hz: env i's movement during the last step().
  std::span<const TrajectoryPoint> trajectory(int i) const;
  // A frame without the target, arm at its initial pose (resets env 0's session: call it
  // before the episodes it would disturb). Throws std::runtime_error if the server fails.
  vision::Frame backgroundFrame();
  // With config.episode_backgrounds: env i's current episode's frame without the target,
  // taken right after its reset (same appearance draw and clutter). Throws std::logic_error
  // when they are off.
  const vision::Frame& episodeBackground(int i) const;
  // The target cylinder and the table top from the server's Spec; nullopt if it gave none.
  std::optional<vision::CylinderGeometry> cylinderGeometry() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reach::agent
