#include "reach/rl/sac.h"

#include <algorithm>
#include <cmath>

#include "reach/rl/hindsight_bc.h"

namespace reach::rl {

Sac::Sac(const OffPolicyConfig& c)
    : OffPolicyAgent("sac", c),
      actor_(nn::mlpWidths(inputDim(), c.hidden, 2 * c.action_dim), nn::Activation::kRelu,
             nn::Activation::kIdentity, std::max(c.batch_size, c.max_act_batch)),
      critics_(2, criticStateDim(), c.action_dim, c.hidden, c.batch_size, c.critic_lr),
      average_(actor_, c.policy_average) {
  const int max_b = std::max(c.batch_size, c.max_act_batch);
  actor_.init(rng_);
  average_.reset(actor_);
  actor_opt_ = nn::Adam<Real>(actor_.params(), {.lr = c.actor_lr});
  critics_.init(rng_);
  log_alpha_ = static_cast<Real>(std::log(c.fixed_alpha.value_or(c.initial_alpha)));
  alpha_opt_ = nn::Adam<Real>({{&log_alpha_, &log_alpha_grad_, 1}}, {.lr = c.alpha_lr});
  target_entropy_ = c.target_entropy.value_or(-static_cast<double>(c.action_dim));
  eps_ = MatR::Zero(c.action_dim, max_b);
  action_ = MatR::Zero(c.action_dim, max_b);
  logp_ = MatR::Zero(1, max_b);
  d_logp_ = MatR::Zero(1, max_b);
  y_ = VecR::Zero(c.batch_size);
  q_data_ = MatR::Zero(1, c.batch_size);
  q_policy_ = MatR::Zero(1, c.batch_size);
  mode_ = MatR::Zero(c.action_dim, c.batch_size);
  d_mode_ = MatR::Zero(c.action_dim, c.batch_size);
}

void Sac::drawNoise(int n) {
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < config_.action_dim; ++i) eps_(i, j) = static_cast<Real>(rng_.normal());
  }
}

void Sac::policy(const ConstMatRef<Real>& input, bool deterministic, MatRef<Real> out) {
  const int n = static_cast<int>(input.cols());
  if (deterministic) {
    nn::Mlp<Real>& net = average_.deterministic(actor_);
    net.forward(input);
    head_.mode<Real>(net.output(n), out);
    return;
  }
  actor_.forward(input);
  drawNoise(n);
  head_.sample<Real>(actor_.output(n), eps_.leftCols(n), out, logp_.leftCols(n));
  for (int j = 0; j < n; ++j) maybeRandomAction(out.col(j));
}

// y = r + gamma * (min_i Q'_i(s', a') - alpha log pi(a'|s')), a' ~ pi(s'), for non-terminal
// samples only.
void Sac::computeTargets(const Batch& batch) {
  const int b = batch.size;
  y_.head(b) = batch.reward.head(b);
  const int n = gatherNonTerminal(batch);
  if (n == 0) return;
  actor_.forward(actorNextState(n));
  drawNoise(n);
  head_.sample<Real>(actor_.output(n), eps_.leftCols(n), critics_.targetAction(n),
                     logp_.leftCols(n));
  const auto q = critics_.minTarget(criticNextState(n));
  const Real gamma = static_cast<Real>(config_.gamma);
  const Real alpha = std::exp(log_alpha_);
  for (int k = 0; k < n; ++k) y_(nonterminal_[k]) += gamma * (q(0, k) - alpha * logp_(0, k));
}

// Actor: minimise mean(alpha log pi(a|s) - min_i Q_i(s, a)) with a reparameterised.
// Alpha: minimise -log_alpha * mean(log pi + target_entropy) (SB3's form).
void Sac::updateActorAndAlpha(const Batch& batch) {
  const int b = actorSamples(batch);
  if (b == 0) return;
  actor_.forward(actorUpdateState(b));
  drawNoise(b);
  head_.sample<Real>(actor_.output(b), eps_.leftCols(b), action_.leftCols(b), logp_.leftCols(b));
  const auto d_action = critics_.minActionGrad(criticUpdateState(b), action_.leftCols(b));
  const Real alpha = std::exp(log_alpha_);
  d_logp_.leftCols(b).setConstant(alpha / static_cast<Real>(b));
  head_.backward<Real>(actor_.output(b), eps_.leftCols(b), action_.leftCols(b), d_action,
                       d_logp_.leftCols(b), actor_.gradOutput(b));
  if (config_.bc_weight > 0) addCloningGrad(batch);
  actor_.zeroGrad();
  actor_.backward(b, true, false);
  actor_opt_.step();
  average_.update(actor_);
  if (!config_.fixed_alpha) {
    log_alpha_grad_ = -static_cast<Real>(logp_.leftCols(b).mean() + target_entropy_);
    alpha_opt_.step();
  }
}

// The cloning term acts on the noise-free action tanh(mean), the one evaluation uses; the
// Q filter compares min_i Q_i of the replayed action (kept by update()) with that of the
// sampled policy action, which the critics evaluated last. The success filter compares the
// reward with q_policy_, which then stays 0: reward > 0 exactly when a sample succeeded.
void Sac::addCloningGrad(const Batch& batch) {
  const int b = batch.size;
  if (!config_.bc_success_filter) critics_.lastMinQ(b, q_policy_.leftCols(b));
  head_.mode<Real>(actor_.output(b), mode_.leftCols(b));
  auto d_mode = d_mode_.leftCols(b);
  d_mode.setZero();
  addFilteredCloningGrad(static_cast<Real>(config_.bc_weight), q_data_.leftCols(b),
                         q_policy_.leftCols(b), mode_.leftCols(b), batch.action.leftCols(b),
                         d_mode);
  const int a = config_.action_dim;
  actor_.gradOutput(b).topRows(a).array() +=
      d_mode.array() * (Real(1) - mode_.leftCols(b).array().square());
}

// Critics: minimise sum_i mean (Q_i(s, a) - y)^2; then actor, alpha and Polyak targets.
void Sac::update(const Batch& batch) {
  const int b = batch.size;
  computeTargets(batch);
  critics_.fit(criticState(b), batch.action.leftCols(b), y_, b);
  if (config_.bc_weight > 0 && config_.bc_success_filter) {
    q_data_.leftCols(b) = batch.reward.head(b).transpose();
  } else if (config_.bc_weight > 0) {
    critics_.lastMinQ(b, q_data_.leftCols(b));  // Q of the replayed actions, before the actor
  }
  updateActorAndAlpha(batch);
  critics_.polyak(static_cast<Real>(config_.tau));
}

void Sac::setLearningRates(double actor_lr, double critic_lr) {
  actor_opt_.setLearningRate(actor_lr);
  critics_.setLearningRate(critic_lr);
}

void Sac::saveModel(nn::BinaryWriter& w) const {
  w.tag("sac");
  actor_.save(w);
  average_.save(w);
  actor_opt_.save(w);
  critics_.save(w);
  w.pod(log_alpha_);
  alpha_opt_.save(w);
}

void Sac::loadModel(nn::BinaryReader& r) {
  r.expectTag("sac");
  actor_.load(r);
  average_.load(r);
  actor_opt_.load(r);
  critics_.load(r);
  log_alpha_ = r.pod<Real>();
  alpha_opt_.load(r);
}

std::vector<const nn::Mlp<Real>*> Sac::networks() const {
  std::vector<const nn::Mlp<Real>*> nets{&actor_};
  critics_.appendNetworks(nets);
  average_.appendNetworks(nets);
  return nets;
}

}  // namespace reach::rl
