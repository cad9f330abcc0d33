#include "reach/agent/agent_factory.h"

#include <algorithm>
#include <stdexcept>

#include "reach/common/action_space.h"
#include "reach/common/observation_layout.h"
#include "reach/rl/sac.h"
#include "reach/rl/td3.h"

namespace reach::agent {

rl::RewardFunction makeReward(const ExperimentConfig& c, double threshold) {
  const auto type = rl::parseRewardType(c.reward);
  if (!type) throw std::invalid_argument("unknown reward type " + c.reward);
  return rl::RewardFunction{*type, threshold};
}

namespace {

// Where each action dimension's joint position lies in the observation, and the action
// space's map from it to action units (refine_contact_free).
std::vector<rl::RefineConfig::ReachedJoint> reachedJoints(const ExperimentConfig& c,
                                                          const rl::EnvSpec& spec) {
  const auto space = findActionSpace(c.stages.back().action_space);
  if (!space || space->activeDims() != spec.action_dim || spec.obs_dim != kObservationSize) {
    throw std::invalid_argument(
        "hyperparameters.refine_contact_free: needs the joint observation and the last "
        "stage's action space");
  }
  std::vector<rl::RefineConfig::ReachedJoint> joints;
  for (int j : space->activeJoints()) {
    joints.push_back({kJointOffset + j, 0.5 * (space->high[j] + space->low[j]),
                      0.5 * (space->high[j] - space->low[j])});
  }
  return joints;
}

}  // namespace

rl::OffPolicyConfig makeAgentConfig(const ExperimentConfig& c, const rl::EnvSpec& spec,
                                    int goal_offset_in_obs, double threshold) {
  const Hyperparameters& hp = c.hp;
  rl::OffPolicyConfig a;
  a.obs_dim = spec.obs_dim;
  a.goal_dim = spec.goal_dim;
  a.action_dim = spec.action_dim;
  a.hidden = hp.hidden;
  a.batch_size = hp.batch_size;
  a.buffer_size = hp.buffer_size;
  a.gamma = hp.gamma;
  a.tau = hp.tau;
  a.actor_lr = hp.actor_lr;
  a.critic_lr = hp.critic_lr;
  a.learning_starts = hp.learning_starts;
  a.train_freq = hp.train_freq;
  a.gradient_steps = hp.gradient_steps;
  a.overlap_collection = hp.overlap_collection;
  a.bc_weight = hp.bc_weight;
  a.bc_success_filter = hp.bc_filter == "success";
  a.policy_average = hp.policy_average;
  a.refine.iterations = hp.refine_iterations;
  a.refine.neighbours = hp.refine_neighbours;
  a.refine.damping = hp.refine_damping;
  a.refine.trust = hp.refine_trust;
  a.refine.explore_fraction = hp.refine_explore_fraction;
  a.refine.explore_noise = hp.refine_explore_noise;
  a.refine.restart = hp.refine_restart;
  a.refine.anchor = hp.refine_anchor;
  if (hp.refine_contact_free) {
    a.refine.contact_free = true;
    a.refine.joints = reachedJoints(c, spec);
  }
  a.normalize = hp.normalize;
  a.max_act_batch = std::max(c.num_envs, 1);
  a.exploration_noise = hp.exploration_noise;
  a.policy_noise = hp.policy_noise;
  a.noise_clip = hp.noise_clip;
  a.policy_delay = hp.policy_delay;
  a.random_action_fraction = hp.random_action_fraction;
  a.fixed_alpha = hp.entropy_coef;
  a.initial_alpha = hp.initial_alpha;
  a.alpha_lr = hp.alpha_lr;
  a.target_entropy = hp.target_entropy;
  const auto strategy = rl::parseHerStrategy(c.her.strategy);
  if (!strategy) throw std::invalid_argument("unknown HER strategy " + c.her.strategy);
  a.her.strategy = *strategy;
  a.her.k = c.her.k;
  a.her.tolerance_fraction = c.her.tolerance_fraction;
  a.her.tolerance_scale = c.her.tolerance_scale;
  a.her.neighbour_candidates = c.her.candidates;
  a.her.goal_offset_in_obs = goal_offset_in_obs;
  // Several tries: an episode ends on success, so relabelled goals must recompute it.
  a.her.terminate_on_success = c.max_tries > 1;
  a.actor_goal_input = !c.observation.fromCamera();
  a.critic_goal_input = !c.observation.fromCamera() || c.observation.critic_sees_target;
  if (c.observation.pixels()) {
    if (spec.pixel_bytes == 0) throw std::invalid_argument("observation.source pixels: no frames");
    a.pixel_bytes = spec.pixel_bytes;
    a.pixel_encoder = {spec.pixel_width, spec.pixel_height, c.observation.channels[0],
                       c.observation.channels[1], c.observation.points};
  }
  a.reward = makeReward(c, threshold);
  a.seed = c.seed;
  return a;
}

std::unique_ptr<rl::OffPolicyAgent> makeAgent(const ExperimentConfig& c, const rl::EnvSpec& spec,
                                              int goal_offset_in_obs, double threshold) {
  const rl::OffPolicyConfig a = makeAgentConfig(c, spec, goal_offset_in_obs, threshold);
  switch (c.algorithm) {
    case Algorithm::kTd3:
      return std::make_unique<rl::Td3>(a);
    case Algorithm::kSac:
      return std::make_unique<rl::Sac>(a);
    case Algorithm::kDdpg: {
      // makeDdpgConfig fixes 10 % random actions; the experiment's setting wins.
      rl::OffPolicyConfig d = rl::makeDdpgConfig(a);
      d.random_action_fraction = c.hp.random_action_fraction;
      return std::make_unique<rl::Td3>(d);
    }
  }
  throw std::invalid_argument("unknown algorithm");
}

}  // namespace reach::agent
