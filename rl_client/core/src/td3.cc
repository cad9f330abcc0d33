#include "reach/rl/td3.h"

#include <algorithm>
#include <stdexcept>

namespace reach::rl {

Td3::Td3(const OffPolicyConfig& c)
    : OffPolicyAgent(c.twin_critics ? "td3" : "ddpg", c),
      actor_(nn::mlpWidths(inputDim(), c.hidden, c.action_dim), nn::Activation::kRelu,
             nn::Activation::kTanh, std::max(c.batch_size, c.max_act_batch)),
      actor_target_(actor_),
      critics_(c.twin_critics ? 2 : 1, criticStateDim(), c.action_dim, c.hidden, c.batch_size,
               c.critic_lr),
      average_(actor_, c.policy_average),
      y_(VecR::Zero(c.batch_size)) {
  // The pixel actor is SAC's (sac.cc): a TD3 actor would never look at the frames.
  if (c.pixel_bytes > 0) {
    throw std::invalid_argument(
        "pixel_bytes: actors that read frames are implemented for SAC only");
  }
  // The cloning term is SAC's (sac.cc): say so rather than ignore the setting.
  if (c.bc_weight > 0) {
    throw std::invalid_argument(
        "bc_weight: cloning of replayed actions is implemented for SAC only");
  }
  actor_.init(rng_);
  actor_target_.copyParamsFrom(actor_);
  average_.reset(actor_);
  actor_opt_ = nn::Adam<Real>(actor_.params(), {.lr = c.actor_lr});
  critics_.init(rng_);
}

void Td3::policy(const ConstMatRef<Real>& input, bool deterministic, MatRef<Real> out) {
  const int n = static_cast<int>(input.cols());
  if (deterministic) {
    nn::Mlp<Real>& net = average_.deterministic(actor_);
    net.forward(input);
    out = net.output(n);
    return;
  }
  actor_.forward(input);
  out = actor_.output(n);
  for (int j = 0; j < n; ++j) {
    if (maybeRandomAction(out.col(j))) continue;
    for (int i = 0; i < config_.action_dim; ++i) {
      const double a = out(i, j) + config_.exploration_noise * rng_.normal();
      out(i, j) = static_cast<Real>(std::clamp(a, -1.0, 1.0));
    }
  }
}

// y = r + gamma * min_i Q'_i(s', clip(pi'(s') + clip(noise))) for non-terminal samples only:
// a batch of one-step episodes needs no target network at all.
void Td3::computeTargets(const Batch& batch) {
  const int b = batch.size;
  y_.head(b) = batch.reward.head(b);
  const int n = gatherNonTerminal(batch);
  if (n == 0) return;
  actor_target_.forward(actorNextState(n));
  auto next_action = critics_.targetAction(n);
  next_action = actor_target_.output(n);
  if (config_.policy_noise > 0) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < config_.action_dim; ++i) {
        const double noise = std::clamp(config_.policy_noise * rng_.normal(), -config_.noise_clip,
                                        config_.noise_clip);
        next_action(i, j) = static_cast<Real>(std::clamp(next_action(i, j) + noise, -1.0, 1.0));
      }
    }
  }
  const auto q = critics_.minTarget(criticNextState(n));
  const Real gamma = static_cast<Real>(config_.gamma);
  for (int k = 0; k < n; ++k) y_(nonterminal_[k]) += gamma * q(0, k);
}

// Deterministic policy gradient through the first critic: minimise -mean Q1(s, pi(s)).
void Td3::updateActor(const Batch& batch) {
  const int b = actorSamples(batch);
  if (b == 0) return;
  actor_.forward(actorUpdateState(b));
  actor_.gradOutput(b) = critics_.firstActionGrad(criticUpdateState(b), actor_.output(b));
  actor_.zeroGrad();
  actor_.backward(b, true, false);
  actor_opt_.step();
  average_.update(actor_);
}

// Critics: minimise sum_i mean (Q_i(s, a) - y)^2; actor and targets every policy_delay updates.
void Td3::update(const Batch& batch) {
  const int b = batch.size;
  computeTargets(batch);
  critics_.fit(criticState(b), batch.action.leftCols(b), y_, b);
  const int delay = std::max(1, config_.policy_delay);
  if ((updates_ + 1) % delay != 0) return;
  updateActor(batch);
  const Real tau = static_cast<Real>(config_.tau);
  actor_target_.polyakFrom(actor_, tau);
  critics_.polyak(tau);
}

void Td3::setLearningRates(double actor_lr, double critic_lr) {
  actor_opt_.setLearningRate(actor_lr);
  critics_.setLearningRate(critic_lr);
}

void Td3::saveModel(nn::BinaryWriter& w) const {
  w.tag(name());
  actor_.save(w);
  actor_target_.save(w);
  average_.save(w);
  actor_opt_.save(w);
  critics_.save(w);
}

void Td3::loadModel(nn::BinaryReader& r) {
  r.expectTag(name());
  actor_.load(r);
  actor_target_.load(r);
  average_.load(r);
  actor_opt_.load(r);
  critics_.load(r);
}

std::vector<const nn::Mlp<Real>*> Td3::networks() const {
  std::vector<const nn::Mlp<Real>*> nets{&actor_, &actor_target_};
  critics_.appendNetworks(nets);
  average_.appendNetworks(nets);
  return nets;
}

OffPolicyConfig makeDdpgConfig(OffPolicyConfig c) {
  c.twin_critics = false;
  c.policy_noise = 0.0;
  c.policy_delay = 1;
  c.random_action_fraction = 0.1;
  return c;
}

std::unique_ptr<Td3> makeDdpg(const OffPolicyConfig& base) {
  return std::make_unique<Td3>(makeDdpgConfig(base));
}

}  // namespace reach::rl
