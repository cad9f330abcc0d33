#include "reach/rl/sac.h"

#include <algorithm>
#include <cmath>

namespace reach::rl {
namespace {

std::vector<int> widths(int in, const std::vector<int>& hidden, int out) {
  std::vector<int> w{in};
  w.insert(w.end(), hidden.begin(), hidden.end());
  w.push_back(out);
  return w;
}

}  // namespace

Sac::Sac(const OffPolicyConfig& c)
    : OffPolicyAgent("sac", c),
      actor_(widths(inputDim(), c.hidden, 2 * c.action_dim), Activation::kRelu,
             Activation::kIdentity, std::max(c.batch_size, c.max_act_batch)) {
  const int max_b = std::max(c.batch_size, c.max_act_batch);
  actor_.init(rng_);
  actor_opt_ = Adam<Real>(actor_.params(), {.lr = c.actor_lr});
  for (int i = 0; i < 2; ++i) {
    critics_[i] = Mlp<Real>(widths(inputDim() + c.action_dim, c.hidden, 1), Activation::kRelu,
                            Activation::kIdentity, c.batch_size);
    critics_[i].init(rng_);
    critic_targets_[i] = critics_[i];
    critic_opts_[i] = Adam<Real>(critics_[i].params(), {.lr = c.critic_lr});
  }
  log_alpha_ = static_cast<Real>(std::log(c.fixed_alpha.value_or(c.initial_alpha)));
  alpha_opt_ = Adam<Real>({{&log_alpha_, &log_alpha_grad_, 1}}, {.lr = c.alpha_lr});
  target_entropy_ = c.target_entropy.value_or(-static_cast<double>(c.action_dim));
  eps_ = MatR::Zero(c.action_dim, max_b);
  action_ = MatR::Zero(c.action_dim, max_b);
  d_action_ = MatR::Zero(c.action_dim, max_b);
  logp_ = MatR::Zero(1, max_b);
  d_logp_ = MatR::Zero(1, max_b);
  y_ = VecR::Zero(c.batch_size);
}

void Sac::drawNoise(int n) {
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < config_.action_dim; ++i) eps_(i, j) = static_cast<Real>(rng_.normal());
  }
}

void Sac::policy(const ConstMatRef<Real>& input, bool deterministic, MatRef<Real> out) {
  const int n = static_cast<int>(input.cols());
  actor_.forward(input);
  if (deterministic) {
    head_.mode<Real>(actor_.output(n), out);
    return;
  }
  drawNoise(n);
  head_.sample<Real>(actor_.output(n), eps_.leftCols(n), out, logp_.leftCols(n));
}

// y = r + gamma * (min_i Q'_i(s', a') - alpha log pi(a'|s')), a' ~ pi(s'), for non-terminal
// samples only.
void Sac::computeTargets(const Batch& batch) {
  const int b = batch.size;
  y_.head(b) = batch.reward.head(b);
  const int n = gatherNonTerminal(batch);
  if (n == 0) return;
  actor_.forward(next_state_nt_.leftCols(n));
  drawNoise(n);
  head_.sample<Real>(actor_.output(n), eps_.leftCols(n), action_.leftCols(n), logp_.leftCols(n));
  const int in = inputDim();
  for (auto& q : critic_targets_) {
    q.input(n).topRows(in) = next_state_nt_.leftCols(n);
    q.input(n).bottomRows(config_.action_dim) = action_.leftCols(n);
    q.forward(n);
  }
  const Real gamma = static_cast<Real>(config_.gamma);
  const Real alpha = std::exp(log_alpha_);
  for (int k = 0; k < n; ++k) {
    const Real q = std::min(critic_targets_[0].output(n)(0, k), critic_targets_[1].output(n)(0, k));
    y_(nonterminal_[k]) += gamma * (q - alpha * logp_(0, k));
  }
}

void Sac::updateCritics(const Batch& batch) {
  const int b = batch.size, in = inputDim();
  const Real scale = Real(2) / static_cast<Real>(b);
  for (int c = 0; c < 2; ++c) {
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

// Actor: minimise mean(alpha log pi(a|s) - min_i Q_i(s, a)) with a reparameterised.
// Alpha: minimise -log_alpha * mean(log pi + target_entropy) (SB3's form).
void Sac::updateActorAndAlpha(int b) {
  const int in = inputDim(), a = config_.action_dim;
  actor_.forward(state_.leftCols(b));
  drawNoise(b);
  head_.sample<Real>(actor_.output(b), eps_.leftCols(b), action_.leftCols(b), logp_.leftCols(b));
  for (auto& q : critics_) {
    q.input(b).topRows(in) = state_.leftCols(b);
    q.input(b).bottomRows(a) = action_.leftCols(b);
    q.forward(b);
  }
  // Only the smaller critic of each sample carries gradient.
  const Real g = Real(-1) / static_cast<Real>(b);
  for (int j = 0; j < b; ++j) {
    const bool first = critics_[0].output(b)(0, j) <= critics_[1].output(b)(0, j);
    critics_[0].gradOutput(b)(0, j) = first ? g : Real(0);
    critics_[1].gradOutput(b)(0, j) = first ? Real(0) : g;
  }
  for (auto& q : critics_) q.backward(b, false, true);
  d_action_.leftCols(b) =
      critics_[0].inputGrad(b).bottomRows(a) + critics_[1].inputGrad(b).bottomRows(a);
  const Real alpha = std::exp(log_alpha_);
  d_logp_.leftCols(b).setConstant(alpha / static_cast<Real>(b));
  head_.backward<Real>(actor_.output(b), eps_.leftCols(b), action_.leftCols(b),
                       d_action_.leftCols(b), d_logp_.leftCols(b), actor_.gradOutput(b));
  actor_.zeroGrad();
  actor_.backward(b, true, false);
  actor_opt_.step();
  if (!config_.fixed_alpha) {
    log_alpha_grad_ = -static_cast<Real>(logp_.leftCols(b).mean() + target_entropy_);
    alpha_opt_.step();
  }
}

void Sac::update(const Batch& batch) {
  computeTargets(batch);
  updateCritics(batch);
  updateActorAndAlpha(batch.size);
  const Real tau = static_cast<Real>(config_.tau);
  for (int c = 0; c < 2; ++c) critic_targets_[c].polyakFrom(critics_[c], tau);
}

void Sac::saveModel(BinaryWriter& w) const {
  w.tag("sac");
  actor_.save(w);
  actor_opt_.save(w);
  for (int c = 0; c < 2; ++c) {
    critics_[c].save(w);
    critic_targets_[c].save(w);
    critic_opts_[c].save(w);
  }
  w.pod(log_alpha_);
  alpha_opt_.save(w);
}

void Sac::loadModel(BinaryReader& r) {
  r.expectTag("sac");
  actor_.load(r);
  actor_opt_.load(r);
  for (int c = 0; c < 2; ++c) {
    critics_[c].load(r);
    critic_targets_[c].load(r);
    critic_opts_[c].load(r);
  }
  log_alpha_ = r.pod<Real>();
  alpha_opt_.load(r);
}

std::vector<const Mlp<Real>*> Sac::networks() const {
  return {&actor_, &critics_[0], &critic_targets_[0], &critics_[1], &critic_targets_[1]};
}

}  // namespace reach::rl
