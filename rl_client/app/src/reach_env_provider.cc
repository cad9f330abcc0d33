#include "reach/agent/reach_env_provider.h"

#include <cstdio>

#include "reach/agent/action_space_adapter.h"
#include "reach/agent/agent_factory.h"
#include "reach/agent/camera_observation_env.h"
#include "reach/agent/grpc_vec_env.h"
#include "reach/common/observation_layout.h"

namespace reach::agent {
namespace {

std::unique_ptr<GrpcVecEnv> makeGrpcEnv(const std::vector<std::string>& servers,
                                        const rpc::ClientSecurity& security,
                                        const ExperimentConfig& c, const EnvRequest& r,
                                        bool fold_resets) {
  GrpcEnvConfig g;
  g.servers = servers;
  g.security = security;
  g.num_envs = r.num_envs;
  g.action_space = r.stage_space;
  g.max_tries = c.max_tries;
  g.reward = makeReward(c, c.curriculum.start);
  g.target_mode = c.target_mode;
  g.seed = r.seed;
  g.physics_rate_hz = c.physics_rate_hz;
  g.sim_timeout_s = c.sim_timeout_s;
  g.appearance = {c.env.appearance, c.env.appearance_redraw_per_reset,
                  c.env.hide_camera_perturbation};
  // Training: a finished one-step episode's step also starts the next (one round trip per
  // episode). Evaluation: every reset takes the evaluation seeds (see runEvaluation).
  g.fold_resets = fold_resets;
  g.frames = r.frames || !r.latent_model.empty() || r.pixel_downsample > 0;
  g.episode_backgrounds = r.episode_backgrounds && g.frames && !fold_resets;
  g.trajectory_rate_hz = r.trajectory_rate_hz;
  // Lost servers, reconnects, fail-overs and dropped episodes: the user must see them.
  g.log = [](const std::string& message) {
    std::fprintf(stderr, "reach-agent: %s\n", message.c_str());
  };
  return std::make_unique<GrpcVecEnv>(std::move(g));
}

// The agent's view of a GrpcVecEnv: its actions in the agent's space, its observation the
// latent of the frames or the frames themselves when asked for.
std::unique_ptr<rl::VecGoalEnv> adapt(std::unique_ptr<GrpcVecEnv> env, const EnvRequest& r) {
  GrpcVecEnv* raw = env.get();
  std::unique_ptr<rl::VecGoalEnv> out = std::move(env);
  if (r.agent_space != r.stage_space) {
    out = std::make_unique<ActionSpaceAdapter>(std::move(out), *findActionSpace(r.agent_space),
                                               *findActionSpace(r.stage_space));
  }
  if (r.latent_model.empty() && r.pixel_downsample <= 0) return out;
  CameraObservation what;
  if (!r.latent_model.empty()) {
    what.encoder = std::make_shared<vision::FeaturePointAutoencoder>(
        vision::loadAutoencoderModel(r.latent_model, r.num_envs));
  }
  if (r.pixel_downsample > 0) {
    const vision::Frame f = raw->backgroundFrame();  // the camera's size, before any episode
    what.pixel_downsample = r.pixel_downsample;
    what.frame_width = f.view.width;
    what.frame_height = f.view.height;
  }
  return std::make_unique<CameraObservationEnv>(
      std::move(out), [raw](int i) -> const vision::Frame& { return raw->frame(i); },
      std::move(what));
}

}  // namespace

std::unique_ptr<rl::VecGoalEnv> ReachEnvProvider::makeEnv(const ExperimentConfig& c,
                                                          const EnvRequest& r) {
  return adapt(makeGrpcEnv(servers_, security_, c, r, true), r);
}

TargetedEnv ReachEnvProvider::makeTargetedEnv(const ExperimentConfig& c, const EnvRequest& r) {
  auto env = makeGrpcEnv(servers_, security_, c, r, false);
  GrpcVecEnv* raw = env.get();
  TargetedEnv t;
  t.env = adapt(std::move(env), r);
  t.set_targets = [raw](std::vector<TargetXyz> targets) { raw->setTargets(std::move(targets)); };
  if (const auto b = raw->baseExclusion()) t.base = ExclusionCircle{b->x, b->y, b->radius};
  if (r.frames) {
    t.frame = [raw](int i) -> const vision::Frame& { return raw->frame(i); };
    t.background = [raw] { return raw->backgroundFrame(); };
    t.geometry = raw->cylinderGeometry();
    if (r.episode_backgrounds) {
      t.episode_background = [raw](int i) -> const vision::Frame& {
        return raw->episodeBackground(i);
      };
    }
  }
  if (r.trajectory_rate_hz > 0.0) {
    t.trajectory = [raw](int i) { return raw->trajectory(i); };
  }
  return t;
}

int ReachEnvProvider::goalOffsetInObs() const { return kDesiredGoalOffset; }

}  // namespace reach::agent
