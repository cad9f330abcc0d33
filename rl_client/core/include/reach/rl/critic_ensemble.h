#pragma once
// The Q critics shared by TD3/DDPG and SAC: one or two Q(s, a) networks, each with its Polyak
// target network and its own Adam optimiser. The algorithms differ only in how they build the
// TD target and which critic gradient drives the actor; this class owns the rest.
#include <vector>

#include "reach/common/rng.h"
#include "reach/nn/adam.h"
#include "reach/nn/binary_io.h"
#include "reach/nn/mlp.h"
#include "reach/rl/nn_types.h"

namespace reach::rl {

class ForkJoin;

class CriticEnsemble {
 public:
  // Networks Q([state; action]) with the given hidden widths, for batches of up to max_batch.
  // Weights are drawn by init(), not here, so that owners can draw their actor first.
  CriticEnsemble(int count, int state_dim, int action_dim, const std::vector<int>& hidden,
                 int max_batch, double lr);
  // The optimisers hold pointers into the networks' heap storage: a move keeps it in place,
  // a copy would leave the copy's optimisers stepping the original.
  CriticEnsemble(const CriticEnsemble&) = delete;
  CriticEnsemble& operator=(const CriticEnsemble&) = delete;
  CriticEnsemble(CriticEnsemble&&) = default;
  CriticEnsemble& operator=(CriticEnsemble&&) = default;

  // Draws each critic's weights in turn and starts its target as a copy.
  void init(Rng& rng);

  int size() const { return static_cast<int>(critics_.size()); }
  const nn::Mlp<Real>& critic(int i) const { return critics_[i]; }

  // The target networks' action input for n samples: write a' here, then call minTarget.
  auto targetAction(int n) { return targets_[0].input(n).bottomRows(action_dim_); }
  // min_i Q'_i(next_state, a') (1 x n), a' as written to targetAction(n).
  ConstMatRef<Real> minTarget(const ConstMatRef<Real>& next_state);

  // One Adam step per critic on its mean squared TD error (Q_i(s, a) - y)^2 over b samples.
  // d_state, when given (state_dim x b): d(sum of the critics' losses)/d(state), for an
  // encoder that makes part of the state.
  void fit(const ConstMatRef<Real>& state, const ConstMatRef<Real>& action, const VecR& y, int b,
           MatR* d_state = nullptr);

  // d(-mean_j Q_1(s_j, a_j)) / da (action_dim x b), for TD3's deterministic policy gradient.
  // The critics' parameter gradients are left alone.
  ConstMatRef<Real> firstActionGrad(const ConstMatRef<Real>& state,
                                    const ConstMatRef<Real>& action);
  // d(-mean_j min_i Q_i(s_j, a_j)) / da (action_dim x b), for SAC's actor: each sample's
  // gradient comes from its smaller critic (ties to the first).
  ConstMatRef<Real> minActionGrad(const ConstMatRef<Real>& state, const ConstMatRef<Real>& action);

  // min_i Q_i of the critics' last evaluation (fit or an action gradient) over b samples.
  void lastMinQ(int b, MatRef<Real> out) const;

  void setLearningRate(double lr);

  // Twin critics: fits and action gradients of the second critic on fork's worker thread
  // (the results are bit-identical either way) while useWorker(true); nullptr: one thread.
  // No effect on one critic. fork must outlive its use here.
  void setWorker(ForkJoin* fork) { fork_ = fork; }
  bool parallel() const { return fork_ != nullptr; }
  // Whether the worker takes its share now (the learner turns it off while the simulator
  // needs the other core: a worker that shares a core with it stalls every hand-off).
  void useWorker(bool on) { use_worker_ = on; }

  // target_i = tau * critic_i + (1 - tau) * target_i.
  void polyak(Real tau);

  void save(nn::BinaryWriter& w) const;
  void load(nn::BinaryReader& r);
  // Critic, then its target, for each critic in turn.
  void appendNetworks(std::vector<const nn::Mlp<Real>*>& nets) const;

 private:
  // Writes [state; action] into q's input and evaluates it.
  void evaluate(nn::Mlp<Real>& q, const ConstMatRef<Real>& state,
                const ConstMatRef<Real>& action) const;
  // Calls each(i) for every critic i, the two of a parallel pair at the same time.
  template <typename Each>
  void forEachCritic(Each&& each);

  int state_dim_, action_dim_;
  std::vector<nn::Mlp<Real>> critics_, targets_;
  std::vector<nn::Adam<Real>> opts_;
  MatR min_q_, d_action_;
  ForkJoin* fork_ = nullptr;
  bool use_worker_ = true;
};

}  // namespace reach::rl
