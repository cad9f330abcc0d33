#include "reach/agent/watched_episode.h"

#include <Eigen/Core>
#include <stdexcept>

namespace reach::agent {
namespace {

constexpr int kMaxSteps = 1000;

// The observation holds single precision; the trajectory has the server's doubles, from which
// the distance is the server's own: hand to target, or to where a physical cylinder stands.
void finish(const rl::StepBatch& step, WatchedEpisode& w) {
  w.achieved = xyzOf(step.obs.achieved_goal, 0);
  w.distance = step.distance(0);
  if (!w.trajectory.empty()) {
    const TrajectoryPoint& first = w.trajectory.front();
    const TrajectoryPoint& last = w.trajectory.back();
    w.target = first.cylinder;
    w.achieved = last.end_effector;
    w.distance =
        (Eigen::Vector3d(last.end_effector.data()) - Eigen::Vector3d(last.cylinder.data())).norm();
  }
  w.success = w.distance < w.threshold;
}

}  // namespace

WatchedEpisode watchEpisode(CheckpointAgent& a, EnvProvider& envs, const TargetXyz& target,
                            double rate_hz) {
  EnvRequest r = a.envRequest();
  r.trajectory_rate_hz = rate_hz;
  TargetedEnv t = envs.makeTargetedEnv(a.config, r);
  rl::VecGoalEnv& env = *t.env;
  rl::OffPolicyAgent& agent = *a.agent;
  env.setRewardFunction(agent.rewardFunction());
  const rl::EnvSpec spec = env.spec();
  rl::GoalObservationBatch obs;
  obs.resize(spec, 1);
  rl::StepBatch step;
  step.resize(spec, 1);
  rl::MatR actions(spec.action_dim, 1);
  t.set_targets({target});
  const std::uint8_t all = 1;
  const std::optional<std::uint64_t> seed;
  env.reset({&all, 1}, {&seed, 1}, obs);

  WatchedEpisode w;
  w.target = xyzOf(obs.desired_goal, 0);
  w.threshold = agent.rewardFunction().threshold;
  w.rate_hz = rate_hz;
  double t0 = 0.0;
  for (w.steps = 1; w.steps <= kMaxSteps; ++w.steps) {
    agent.act(obs, true, actions);
    agent.refineActions(obs, actions);
    env.step(actions, step);
    if (t.trajectory) {
      for (TrajectoryPoint p : t.trajectory(0)) {
        p.t += t0;
        w.trajectory.push_back(std::move(p));
      }
      if (!w.trajectory.empty()) t0 = w.trajectory.back().t;
    }
    if (step.terminated[0] || step.truncated[0]) {
      finish(step, w);
      return w;
    }
    obs.observation = step.obs.observation;
    obs.achieved_goal = step.obs.achieved_goal;
    obs.desired_goal = step.obs.desired_goal;
  }
  throw std::runtime_error("the episode did not end within " + std::to_string(kMaxSteps) +
                           " steps");
}

}  // namespace reach::agent
