#include "reach/rl/td3.h"

#include <algorithm>

namespace reach::rl {
namespace {

std::vector<int> widths(int in, const std::vector<int>& hidden, int out) {
  std::vector<int> w{in};
  w.insert(w.end(), hidden.begin(), hidden.end());
  w.push_back(out);
  return w;
}

}  // namespace

Td3::Td3(const OffPolicyConfig& c)
    : OffPolicyAgent(c.twin_critics ? "td3" : "ddpg", c),
      actor_(widths(inputDim(), c.hidden, c.action_dim), Activation::kRelu, Activation::kTanh,
             std::max(c.batch_size, c.max_act_batch)),
      actor_target_(actor_),
      y_(VecR::Zero(c.batch_size)) {
  actor_.init(rng_);
  actor_target_.copyParamsFrom(actor_);
  actor_opt_ = Adam<Real>(actor_.params(), {.lr = c.actor_lr});
  critics_.reserve(2);
  critic_targets_.reserve(2);
  critic_opts_.reserve(2);
  for (int i = 0; i < numCritics(); ++i) {
    critics_.emplace_back(widths(inputDim() + c.action_dim, c.hidden, 1), Activation::kRelu,
                          Activation::kIdentity, c.batch_size);
    critics_.back().init(rng_);
    critic_targets_.push_back(critics_.back());
    critic_opts_.emplace_back(critics_.back().params(), AdamConfig{.lr = c.critic_lr});
  }
}

void Td3::policy(const ConstMatRef<Real>& input, bool deterministic, MatRef<Real> out) {
  const int n = static_cast<int>(input.cols());
  actor_.forward(input);
  out = actor_.output(n);
  if (deterministic) return;
  for (int j = 0; j < n; ++j) {
    if (config_.random_action_fraction > 0 && rng_.uniform() < config_.random_action_fraction) {
      for (int i = 0; i < config_.action_dim; ++i) {
        out(i, j) = static_cast<Real>(rng_.uniform(-1.0, 1.0));
      }
      continue;
    }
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
  actor_target_.forward(next_state_nt_.leftCols(n));
  const int in = inputDim();
  auto next_action = critic_targets_[0].input(n).bottomRows(config_.action_dim);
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
  critic_targets_[0].input(n).topRows(in) = next_state_nt_.leftCols(n);
  for (int c = 1; c < numCritics(); ++c) {
    critic_targets_[c].input(n) = critic_targets_[0].input(n);
  }
  for (int c = 0; c < numCritics(); ++c) critic_targets_[c].forward(n);
  const Real gamma = static_cast<Real>(config_.gamma);
  for (int k = 0; k < n; ++k) {
    Real q = critic_targets_[0].output(n)(0, k);
    for (int c = 1; c < numCritics(); ++c) q = std::min(q, critic_targets_[c].output(n)(0, k));
    y_(nonterminal_[k]) += gamma * q;
  }
}

// Sum of the critics' mean squared TD errors.
void Td3::updateCritics(const Batch& batch) {
  const int b = batch.size, in = inputDim();
  const Real scale = Real(2) / static_cast<Real>(b);
  for (int c = 0; c < numCritics(); ++c) {
    Mlp<Real>& q = critics_[c];
    q.input(b).topRows(in) = state_.leftCols(b);
    q.input(b).bottomRows(config_.action_dim) = batch.action.leftCols(b);
    q.forward(b);
    q.gradOutput(b) = scale * (q.output(b) - y_.head(b).transpose());
    q.zeroGrad();
    q.backward(b, true, false);
    critic_opts_[c].step();
  }
}

// Deterministic policy gradient through the first critic: minimise -mean Q1(s, pi(s)).
void Td3::updateActor(int b) {
  const int in = inputDim();
  actor_.forward(state_.leftCols(b));
  Mlp<Real>& q = critics_[0];
  q.input(b).topRows(in) = state_.leftCols(b);
  q.input(b).bottomRows(config_.action_dim) = actor_.output(b);
  q.forward(b);
  q.gradOutput(b).setConstant(Real(-1) / static_cast<Real>(b));
  q.backward(b, false, true);
  actor_.gradOutput(b) = q.inputGrad(b).bottomRows(config_.action_dim);
  actor_.zeroGrad();
  actor_.backward(b, true, false);
  actor_opt_.step();
}

void Td3::update(const Batch& batch) {
  computeTargets(batch);
  updateCritics(batch);
  const int delay = std::max(1, config_.policy_delay);
  if ((updates_ + 1) % delay != 0) return;
  updateActor(batch.size);
  const Real tau = static_cast<Real>(config_.tau);
  actor_target_.polyakFrom(actor_, tau);
  for (int c = 0; c < numCritics(); ++c) critic_targets_[c].polyakFrom(critics_[c], tau);
}

void Td3::saveModel(BinaryWriter& w) const {
  w.tag(name());
  actor_.save(w);
  actor_target_.save(w);
  actor_opt_.save(w);
  for (int c = 0; c < numCritics(); ++c) {
    critics_[c].save(w);
    critic_targets_[c].save(w);
    critic_opts_[c].save(w);
  }
}

void Td3::loadModel(BinaryReader& r) {
  r.expectTag(name());
  actor_.load(r);
  actor_target_.load(r);
  actor_opt_.load(r);
  for (int c = 0; c < numCritics(); ++c) {
    critics_[c].load(r);
    critic_targets_[c].load(r);
    critic_opts_[c].load(r);
  }
}

std::vector<const Mlp<Real>*> Td3::networks() const {
  std::vector<const Mlp<Real>*> nets{&actor_, &actor_target_};
  for (int c = 0; c < numCritics(); ++c) {
    nets.push_back(&critics_[c]);
    nets.push_back(&critic_targets_[c]);
  }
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
