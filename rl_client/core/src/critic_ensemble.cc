#include "reach/rl/critic_ensemble.h"

#include <algorithm>

#include "reach/rl/fork_join.h"

namespace reach::rl {

CriticEnsemble::CriticEnsemble(int count, int state_dim, int action_dim,
                               const std::vector<int>& hidden, int max_batch, double lr)
    : state_dim_(state_dim),
      action_dim_(action_dim),
      min_q_(MatR::Zero(1, max_batch)),
      d_action_(MatR::Zero(action_dim, max_batch)) {
  const std::vector<int> widths = nn::mlpWidths(state_dim + action_dim, hidden, 1);
  critics_.reserve(count);
  opts_.reserve(count);
  for (int i = 0; i < count; ++i) {
    critics_.emplace_back(widths, nn::Activation::kRelu, nn::Activation::kIdentity, max_batch);
    opts_.emplace_back(critics_.back().params(), nn::AdamConfig{.lr = lr});
  }
  targets_ = critics_;
}

template <typename Each>
void CriticEnsemble::forEachCritic(Each&& each) {
  if (fork_ && use_worker_ && size() == 2) {
    fork_->run(each);
    return;
  }
  for (int i = 0; i < size(); ++i) each(i);
}

void CriticEnsemble::init(Rng& rng) {
  for (int i = 0; i < size(); ++i) {
    critics_[i].init(rng);
    targets_[i].copyParamsFrom(critics_[i]);
  }
}

ConstMatRef<Real> CriticEnsemble::minTarget(const ConstMatRef<Real>& next_state) {
  const int n = static_cast<int>(next_state.cols());
  targets_[0].input(n).topRows(state_dim_) = next_state;
  for (int i = 1; i < size(); ++i) targets_[i].input(n) = targets_[0].input(n);
  forEachCritic([&](int i) { targets_[i].forward(n); });
  for (int k = 0; k < n; ++k) {
    Real q = targets_[0].output(n)(0, k);
    for (int i = 1; i < size(); ++i) q = std::min(q, targets_[i].output(n)(0, k));
    min_q_(0, k) = q;
  }
  return min_q_.leftCols(n);
}

void CriticEnsemble::fit(const ConstMatRef<Real>& state, const ConstMatRef<Real>& action,
                         const VecR& y, int b, MatR* d_state) {
  const Real scale = Real(2) / static_cast<Real>(b);
  forEachCritic([&](int i) {
    nn::Mlp<Real>& q = critics_[i];
    evaluate(q, state, action);
    q.gradOutput(b) = scale * (q.output(b) - y.head(b).transpose());
    q.zeroGrad();
    q.backward(b, true, d_state != nullptr);
    opts_[i].step();
  });
  // Summed in the critics' order, so that the sum is the same with or without the worker.
  if (!d_state) return;
  d_state->leftCols(b).setZero();
  for (auto& q : critics_) d_state->leftCols(b) += q.inputGrad(b).topRows(state_dim_);
}

void CriticEnsemble::evaluate(nn::Mlp<Real>& q, const ConstMatRef<Real>& state,
                              const ConstMatRef<Real>& action) const {
  const int b = static_cast<int>(state.cols());
  q.input(b).topRows(state_dim_) = state;
  q.input(b).bottomRows(action_dim_) = action;
  q.forward(b);
}

ConstMatRef<Real> CriticEnsemble::firstActionGrad(const ConstMatRef<Real>& state,
                                                  const ConstMatRef<Real>& action) {
  const int b = static_cast<int>(state.cols());
  nn::Mlp<Real>& q = critics_[0];
  evaluate(q, state, action);
  q.gradOutput(b).setConstant(Real(-1) / static_cast<Real>(b));
  q.backward(b, false, true);
  return q.inputGrad(b).bottomRows(action_dim_);
}

ConstMatRef<Real> CriticEnsemble::minActionGrad(const ConstMatRef<Real>& state,
                                                const ConstMatRef<Real>& action) {
  const int b = static_cast<int>(state.cols());
  forEachCritic([&](int i) { evaluate(critics_[i], state, action); });
  const Real g = Real(-1) / static_cast<Real>(b);
  for (int j = 0; j < b; ++j) {
    int smallest = 0;
    for (int i = 1; i < size(); ++i) {
      if (!(critics_[smallest].output(b)(0, j) <= critics_[i].output(b)(0, j))) smallest = i;
    }
    for (int i = 0; i < size(); ++i) critics_[i].gradOutput(b)(0, j) = i == smallest ? g : Real(0);
  }
  forEachCritic([&](int i) { critics_[i].backward(b, false, true); });
  auto d_action = d_action_.leftCols(b);
  d_action = critics_[0].inputGrad(b).bottomRows(action_dim_);
  for (int i = 1; i < size(); ++i) d_action += critics_[i].inputGrad(b).bottomRows(action_dim_);
  return d_action;
}

void CriticEnsemble::lastMinQ(int b, MatRef<Real> out) const {
  out = critics_[0].output(b);
  for (int i = 1; i < size(); ++i) out = out.cwiseMin(critics_[i].output(b));
}

void CriticEnsemble::setLearningRate(double lr) {
  for (auto& opt : opts_) opt.setLearningRate(lr);
}

void CriticEnsemble::polyak(Real tau) {
  for (int i = 0; i < size(); ++i) targets_[i].polyakFrom(critics_[i], tau);
}

void CriticEnsemble::save(nn::BinaryWriter& w) const {
  for (int i = 0; i < size(); ++i) {
    critics_[i].save(w);
    targets_[i].save(w);
    opts_[i].save(w);
  }
}

void CriticEnsemble::load(nn::BinaryReader& r) {
  for (int i = 0; i < size(); ++i) {
    critics_[i].load(r);
    targets_[i].load(r);
    opts_[i].load(r);
  }
}

void CriticEnsemble::appendNetworks(std::vector<const nn::Mlp<Real>*>& nets) const {
  for (int i = 0; i < size(); ++i) {
    nets.push_back(&critics_[i]);
    nets.push_back(&targets_[i]);
  }
}

}  // namespace reach::rl
