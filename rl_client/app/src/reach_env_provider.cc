#include "reach/agent/reach_env_provider.h"

#include "reach/agent/action_space_adapter.h"
#include "reach/agent/agent_factory.h"
#include "reach/agent/grpc_vec_env.h"
#include "reach/common/observation_layout.h"

namespace reach::agent {
namespace {

std::unique_ptr<GrpcVecEnv> makeGrpcEnv(const std::vector<std::string>& servers,
                                        const ExperimentConfig& c, const EnvRequest& r) {
  GrpcEnvConfig g;
  g.servers = servers;
  g.num_envs = r.num_envs;
  g.action_space = r.stage_space;
  g.max_tries = c.max_tries;
  g.reward = makeReward(c, c.curriculum.start);
  g.target_mode = c.target_mode;
  g.seed = r.seed;
  g.physics_rate_hz = c.physics_rate_hz;
  g.sim_timeout_s = c.sim_timeout_s;
  // Targets drawn here from the reset seeds: one round trip per one-step episode.
  g.client_targets = true;
  return std::make_unique<GrpcVecEnv>(std::move(g));
}

std::unique_ptr<rl::VecGoalEnv> adapt(std::unique_ptr<GrpcVecEnv> env, const EnvRequest& r) {
  if (r.agent_space == r.stage_space) return env;
  return std::make_unique<ActionSpaceAdapter>(std::move(env), *findActionSpace(r.agent_space),
                                              *findActionSpace(r.stage_space));
}

}  // namespace

std::unique_ptr<rl::VecGoalEnv> ReachEnvProvider::makeEnv(const ExperimentConfig& c,
                                                          const EnvRequest& r) {
  return adapt(makeGrpcEnv(servers_, c, r), r);
}

TargetedEnv ReachEnvProvider::makeTargetedEnv(const ExperimentConfig& c, const EnvRequest& r) {
  auto env = makeGrpcEnv(servers_, c, r);
  GrpcVecEnv* raw = env.get();
  TargetedEnv t;
  t.env = adapt(std::move(env), r);
  t.set_targets = [raw](std::vector<TargetXyz> targets) { raw->setTargets(std::move(targets)); };
  return t;
}

int ReachEnvProvider::goalOffsetInObs() const { return kDesiredGoalOffset; }

}  // namespace reach::agent
