#include "reach/rl/env.h"

#include <stdexcept>

namespace reach::rl {
namespace {

void putColumn(MatR& m, int col, const std::vector<double>& v) {
  for (int r = 0; r < static_cast<int>(v.size()); ++r) m(r, col) = static_cast<Real>(v[r]);
}

void putObservation(GoalObservationBatch& out, int col, const GoalObservation& o) {
  putColumn(out.observation, col, o.observation);
  putColumn(out.achieved_goal, col, o.achieved_goal);
  putColumn(out.desired_goal, col, o.desired_goal);
}

}  // namespace

void GoalObservationBatch::resize(const EnvSpec& spec, int n) {
  observation = MatR::Zero(spec.obs_dim, n);
  achieved_goal = MatR::Zero(spec.goal_dim, n);
  desired_goal = MatR::Zero(spec.goal_dim, n);
  pixels.assign(static_cast<std::size_t>(n) * spec.pixel_bytes, 0);
}

void StepBatch::resize(const EnvSpec& spec, int n) {
  obs.resize(spec, n);
  reward = VecR::Zero(n);
  distance = VecR::Zero(n);
  terminated.assign(n, 0);
  truncated.assign(n, 0);
  success.assign(n, 0);
  dropped.assign(n, 0);
  touched.assign(n, 0);
}

SerialVecEnv::SerialVecEnv(std::vector<std::unique_ptr<GoalEnv>> envs) : envs_(std::move(envs)) {
  if (envs_.empty()) throw std::invalid_argument("SerialVecEnv needs at least one env");
  action_.resize(envs_.front()->spec().action_dim);
}

void SerialVecEnv::reset(std::span<const std::uint8_t> mask,
                         std::span<const std::optional<std::uint64_t>> seeds,
                         GoalObservationBatch& out) {
  for (int i = 0; i < numEnvs(); ++i) {
    if (mask[i]) putObservation(out, i, envs_[i]->reset(seeds[i]));
  }
}

void SerialVecEnv::step(const ConstMatRef<Real>& actions, StepBatch& out) {
  for (int i = 0; i < numEnvs(); ++i) {
    for (int a = 0; a < static_cast<int>(action_.size()); ++a) action_[a] = actions(a, i);
    const StepResult r = envs_[i]->step(action_);
    putObservation(out.obs, i, r.obs);
    out.reward(i) = static_cast<Real>(r.reward);
    out.distance(i) = static_cast<Real>(r.info.distance);
    out.terminated[i] = r.terminated;
    out.truncated[i] = r.truncated;
    out.success[i] = r.info.success;
    out.dropped[i] = 0;
  }
}

void SerialVecEnv::setRewardFunction(const RewardFunction& reward) {
  for (auto& env : envs_) env->setRewardFunction(reward);
}

}  // namespace reach::rl
