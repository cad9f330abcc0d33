#pragma once
// Lets one agent continue from a stage with fewer joints (A1) to one with more (A3): the agent
// acts in the larger space; its actions become joint targets there, are clamped to the
// stage's bounds and normalised into the stage's space for the wrapped env. Joints the stage
// does not move are held at the stage's (fixed) value, so those action dimensions have no
// effect until their stage comes.
#include <memory>

#include "reach/common/action_space.h"
#include "reach/rl/env.h"

namespace reach::agent {

class ActionSpaceAdapter final : public rl::VecEnvWrapper {
 public:
  // Throws std::invalid_argument unless the inner env acts in `stage` and every joint the
  // stage moves is also moved by `agent`.
  ActionSpaceAdapter(std::unique_ptr<rl::VecGoalEnv> inner, ActionSpace agent, ActionSpace stage);

  rl::EnvSpec spec() const override;
  void step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) override;

 private:
  ActionSpace agent_, stage_;
  rl::MatR stage_actions_;
};

// True when every joint `inner` moves is moved by `outer`.
bool jointsNested(const ActionSpace& inner, const ActionSpace& outer);

}  // namespace reach::agent
