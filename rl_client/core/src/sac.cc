#include "reach/rl/sac.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "reach/rl/hindsight_bc.h"

namespace reach::rl {

namespace {

int encoderFeatures(const OffPolicyConfig& c) {
  return c.pixel_bytes > 0 ? 2 * c.pixel_encoder.points : 0;
}

// Critics that see neither the goal nor the target need the frame too.
int criticFeatures(const OffPolicyConfig& c) {
  return c.critic_goal_input ? 0 : encoderFeatures(c);
}

}  // namespace

Sac::Sac(const OffPolicyConfig& c)
    : OffPolicyAgent("sac", c),
      actor_(nn::mlpWidths(inputDim() + encoderFeatures(c), c.hidden, 2 * c.action_dim),
             nn::Activation::kRelu, nn::Activation::kIdentity,
             std::max(c.batch_size, c.max_act_batch)),
      critics_(2, criticStateDim() + criticFeatures(c), c.action_dim, c.hidden, c.batch_size,
               c.critic_lr),
      average_(actor_, c.policy_average) {
  const int max_b = std::max(c.batch_size, c.max_act_batch);
  if (c.pixel_bytes > 0) {
    const nn::KeypointEncoderConfig& e = c.pixel_encoder;
    if (e.width * e.height * 3 != c.pixel_bytes) {
      throw std::invalid_argument("Sac: the pixel encoder's frame size differs from pixel_bytes");
    }
    if (c.policy_average > 0) {
      throw std::invalid_argument("Sac: no averaged actor with a pixel encoder (it would lag it)");
    }
    encoder_.emplace(e, max_b);
    encoder_->init(rng_);
    encoder_opt_ = nn::Adam<Real>(encoder_->params(), {.lr = c.actor_lr});
    if (criticFeatures(c) > 0) {
      critic_encoder_.emplace(e, c.batch_size);
      critic_encoder_->init(rng_);
      critic_encoder_opt_ = nn::Adam<Real>(critic_encoder_->params(), {.lr = c.critic_lr});
      critic_in_ = MatR::Zero(criticStateDim() + criticFeatures(c), c.batch_size);
      d_critic_in_ = critic_in_;
    }
  }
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

template <typename FrameOf>
void Sac::setActorInput(nn::Mlp<Real>& net, const ConstMatRef<Real>& state, int n, FrameOf frame) {
  if (!encoder_) {
    net.input(n) = state;
    return;
  }
  for (int k = 0; k < n; ++k) encoder_->setInput(k, frame(k));
  encoder_->forward(n);
  net.input(n).topRows(inputDim()) = state;
  net.input(n).bottomRows(encoder_->featureSize()) = encoder_->features(n);
}

void Sac::policy(const ConstMatRef<Real>& input, bool deterministic, MatRef<Real> out) {
  const int n = static_cast<int>(input.cols());
  const std::size_t bytes = static_cast<std::size_t>(config_.pixel_bytes);
  const auto frame = [&](int k) { return act_pixels_ + k * bytes; };
  if (deterministic) {
    nn::Mlp<Real>& net = average_.deterministic(actor_);
    setActorInput(net, input, n, frame);
    net.forward(n);
    head_.mode<Real>(net.output(n), out);
    return;
  }
  setActorInput(actor_, input, n, frame);
  actor_.forward(n);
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
  if (encoder_) throw std::logic_error("Sac: a pixel actor learns from one-step episodes only");
  actor_.forward(actorNextState(n));
  drawNoise(n);
  head_.sample<Real>(actor_.output(n), eps_.leftCols(n), critics_.targetAction(n),
                     logp_.leftCols(n));
  const auto q = critics_.minTarget(criticNextState(n));
  const Real gamma = static_cast<Real>(config_.gamma);
  const Real alpha = std::exp(log_alpha_);
  for (int k = 0; k < n; ++k) y_(nonterminal_[k]) += gamma * (q(0, k) - alpha * logp_(0, k));
}

ConstMatRef<Real> Sac::criticInput(const Batch& batch) {
  const int b = batch.size;
  if (!critic_encoder_) return criticState(b);
  for (int k = 0; k < b; ++k) critic_encoder_->setInput(k, replay().pixelsAt(batch.slot[k]));
  critic_encoder_->forward(b);
  critic_in_.topRows(criticStateDim()).leftCols(b) = criticState(b);
  critic_in_.bottomRows(critic_encoder_->featureSize()).leftCols(b) = critic_encoder_->features(b);
  return critic_in_.leftCols(b);
}

// Actor: minimise mean(alpha log pi(a|s) - min_i Q_i(s, a)) with a reparameterised.
// Alpha: minimise -log_alpha * mean(log pi + target_entropy) (SB3's form).
void Sac::updateActorAndAlpha(const Batch& batch) {
  const int b = actorSamples(batch);
  if (b == 0) return;
  const auto frame = [&](int k) { return replay().pixelsAt(batch.slot[actor_columns_[k]]); };
  setActorInput(actor_, actorUpdateState(b), b, frame);
  actor_.forward(b);
  drawNoise(b);
  head_.sample<Real>(actor_.output(b), eps_.leftCols(b), action_.leftCols(b), logp_.leftCols(b));
  // A symmetric pixel agent's critics judge the actor on the keypoints their encoder drew
  // for the batch (all of it: its samples keep their own frames).
  const auto d_action = critics_.minActionGrad(
      critic_encoder_ ? ConstMatRef<Real>(critic_in_.leftCols(b)) : criticUpdateState(b),
      action_.leftCols(b));
  const Real alpha = std::exp(log_alpha_);
  d_logp_.leftCols(b).setConstant(alpha / static_cast<Real>(b));
  head_.backward<Real>(actor_.output(b), eps_.leftCols(b), action_.leftCols(b), d_action,
                       d_logp_.leftCols(b), actor_.gradOutput(b));
  if (config_.bc_weight > 0) addCloningGrad(batch);
  actor_.zeroGrad();
  actor_.backward(b, true, encoder_.has_value());
  actor_opt_.step();
  average_.update(actor_);
  if (encoder_) {
    // End to end: the actor's loss reaches the convolutions through the keypoints.
    encoder_->zeroGrad();
    encoder_->backward(b, actor_.inputGrad(b).bottomRows(encoder_->featureSize()));
    encoder_opt_.step();
  }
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
  const ConstMatRef<Real> critic_state = criticInput(batch);
  critics_.fit(critic_state, batch.action.leftCols(b), y_, b,
               critic_encoder_ ? &d_critic_in_ : nullptr);
  if (critic_encoder_) {
    critic_encoder_->zeroGrad();
    critic_encoder_->backward(b, d_critic_in_.bottomRows(critic_encoder_->featureSize()));
    critic_encoder_opt_.step();
  }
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
  if (encoder_) encoder_opt_.setLearningRate(actor_lr);
  if (critic_encoder_) critic_encoder_opt_.setLearningRate(critic_lr);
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
  if (encoder_) {
    encoder_->save(w);
    encoder_opt_.save(w);
  }
  if (critic_encoder_) {
    critic_encoder_->save(w);
    critic_encoder_opt_.save(w);
  }
}

void Sac::loadModel(nn::BinaryReader& r) {
  r.expectTag("sac");
  actor_.load(r);
  average_.load(r);
  actor_opt_.load(r);
  critics_.load(r);
  log_alpha_ = r.pod<Real>();
  // alpha = exp(log alpha) must be a finite float (e^88.7 is the largest).
  if (!(std::isfinite(log_alpha_) && log_alpha_ <= 80)) {
    throw std::runtime_error("checkpoint: sac: log alpha " + std::to_string(log_alpha_) +
                             " (at most 80)");
  }
  alpha_opt_.load(r);
  if (encoder_) {
    encoder_->load(r);
    encoder_opt_.load(r);
  }
  if (critic_encoder_) {
    critic_encoder_->load(r);
    critic_encoder_opt_.load(r);
  }
}

std::vector<const nn::Mlp<Real>*> Sac::networks() const {
  std::vector<const nn::Mlp<Real>*> nets{&actor_};
  critics_.appendNetworks(nets);
  average_.appendNetworks(nets);
  return nets;
}

}  // namespace reach::rl
