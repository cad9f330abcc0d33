#include "reach/agent/action_space_adapter.h"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace reach::agent {

bool jointsNested(const ActionSpace& inner, const ActionSpace& outer) {
  const auto o = outer.activeJoints();
  for (int j : inner.activeJoints()) {
    if (std::find(o.begin(), o.end(), j) == o.end()) return false;
  }
  return true;
}

ActionSpaceAdapter::ActionSpaceAdapter(std::unique_ptr<rl::VecGoalEnv> inner, ActionSpace agent,
                                       ActionSpace stage)
    : VecEnvWrapper(std::move(inner)), agent_(std::move(agent)), stage_(std::move(stage)) {
  if (inner_->spec().action_dim != stage_.activeDims()) {
    throw std::invalid_argument("ActionSpaceAdapter: env does not act in " + stage_.name);
  }
  if (!jointsNested(stage_, agent_)) {
    throw std::invalid_argument("stage " + stage_.name + " moves joints that " + agent_.name +
                                " does not");
  }
  stage_actions_.resize(stage_.activeDims(), inner_->numEnvs());
}

rl::EnvSpec ActionSpaceAdapter::spec() const {
  rl::EnvSpec s = inner_->spec();
  s.action_dim = agent_.activeDims();
  return s;
}

void ActionSpaceAdapter::step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) {
  const int na = agent_.activeDims(), ns = stage_.activeDims();
  std::array<double, 6> a{}, targets{}, s{};
  for (Eigen::Index j = 0; j < actions.cols(); ++j) {
    for (int i = 0; i < na; ++i) a[i] = actions(i, j);
    agent_.toJointTargets(std::span<const double>(a.data(), na), targets);
    stage_.toNormalised(targets, std::span<double>(s.data(), ns));
    for (int i = 0; i < ns; ++i) stage_actions_(i, j) = static_cast<rl::Real>(s[i]);
  }
  inner_->step(stage_actions_.leftCols(actions.cols()), out);
}

}  // namespace reach::agent
