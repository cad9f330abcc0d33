#pragma once
// Where the trainer gets its environments: reach-server sessions in the app, the toy arm in
// tests. The agent may act in a larger action space than the stage's (a staged curriculum
// that continues one agent from A1 to A3); the provider then adapts the actions.
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "reach/agent/evaluation.h"
#include "reach/agent/experiment_config.h"
#include "reach/agent/image_target_env.h"
#include "reach/common/trajectory.h"
#include "reach/rl/env.h"
#include "reach/vision/frame.h"

namespace reach::agent {

struct EnvRequest {
  std::string stage_space;  // the joints that move in this stage
  std::string agent_space;  // the space the agent's actions are normalised in
  int num_envs = 1;
  std::uint64_t seed = 0;
  bool frames = false;  // every episode begins with a top-view frame (TargetedEnv::frame)
  // With frames, for evaluation: each episode also brings its frame without the target
  // (TargetedEnv::episode_background), one more frame per episode.
  bool episode_backgrounds = false;
  // Set: the env observes the latent of this autoencoder model file instead of the target
  // (camera_observation_env.h; frames are then taken whatever `frames` says).
  std::string latent_model = {};
  // > 0: each observation carries its episode's first frame, downsampled by this factor
  // (observation.source pixels).
  int pixel_downsample = 0;
  // > 0: each step brings the movement the server simulated (TargetedEnv::trajectory).
  double trajectory_rate_hz = 0.0;
};

struct TargetedEnv {
  std::unique_ptr<rl::VecGoalEnv> env;
  SetTargets set_targets;               // explicit targets for the next resets
  std::optional<ExclusionCircle> base;  // for the targets picture, when the env knows it
  // With EnvRequest.frames: env i's current episode's first frame; a frame without the
  // target (arm at its initial pose, before the first episode); the target's geometry.
  FrameOf frame;
  std::function<vision::Frame()> background;
  // With EnvRequest.episode_backgrounds: env i's current episode's frame without the target,
  // the same look as its frame (under an appearance the scene changes per episode).
  FrameOf episode_background;
  std::optional<vision::CylinderGeometry> geometry;
  // With EnvRequest.trajectory_rate_hz: env i's movement during the last step.
  std::function<std::span<const TrajectoryPoint>(int env)> trajectory;
};

// The camera observation the experiment's agent needs (observation.source) on r: the run's
// autoencoder model for latent agents, the downsampling for pixel actors.
inline void requestCameraObservation(const ExperimentConfig& c, const std::string& latent_model,
                                     EnvRequest& r) {
  r.latent_model = c.observation.latent() ? latent_model : "";
  r.pixel_downsample = c.observation.pixels() ? c.observation.pixel_downsample : 0;
}

class EnvProvider {
 public:
  virtual ~EnvProvider() = default;
  virtual std::unique_ptr<rl::VecGoalEnv> makeEnv(const ExperimentConfig& c,
                                                  const EnvRequest& r) = 0;
  // For evaluation: its every reset honours the caller's reset seeds.
  virtual TargetedEnv makeTargetedEnv(const ExperimentConfig& c, const EnvRequest& r) = 0;
  // Where the observation carries the desired goal (for HER relabelling).
  virtual int goalOffsetInObs() const = 0;
};

}  // namespace reach::agent
