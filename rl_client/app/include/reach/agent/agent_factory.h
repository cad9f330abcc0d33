#pragma once
// From an experiment's settings to a ready OffPolicyAgent (TD3, SAC or DDPG) for an env spec.
#include <memory>

#include "reach/agent/experiment_config.h"
#include "reach/rl/env.h"
#include "reach/rl/off_policy.h"

namespace reach::agent {

rl::RewardFunction makeReward(const ExperimentConfig& c, double threshold);
// goal_offset_in_obs: where the observation carries the desired goal (3 for Reach).
rl::OffPolicyConfig makeAgentConfig(const ExperimentConfig& c, const rl::EnvSpec& spec,
                                    int goal_offset_in_obs, double threshold);
std::unique_ptr<rl::OffPolicyAgent> makeAgent(const ExperimentConfig& c, const rl::EnvSpec& spec,
                                              int goal_offset_in_obs, double threshold);

}  // namespace reach::agent
