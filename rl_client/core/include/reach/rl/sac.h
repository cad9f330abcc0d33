#pragma once
// SAC (Haarnoja et al. 2018, with automatic entropy tuning): tanh-squashed Gaussian actor,
// twin critics with Polyak targets, entropy coefficient either fixed or tuned toward a target
// entropy (default -dim(A)).
#include "reach/nn/adam.h"
#include "reach/rl/critic_ensemble.h"
#include "reach/rl/off_policy.h"
#include "reach/rl/policy_average.h"
#include "reach/rl/squashed_gaussian.h"

namespace reach::rl {

class Sac final : public OffPolicyAgent {
 public:
  explicit Sac(const OffPolicyConfig& config);

  double alpha() const { return std::exp(static_cast<double>(log_alpha_)); }
  const nn::Mlp<Real>& actor() const { return actor_; }

 protected:
  void update(const Batch& batch) override;
  void policy(const ConstMatRef<Real>& input, bool deterministic, MatRef<Real> out) override;
  void setLearningRates(double actor_lr, double critic_lr) override;
  void saveModel(nn::BinaryWriter& w) const override;
  void loadModel(nn::BinaryReader& r) override;
  std::vector<const nn::Mlp<Real>*> networks() const override;

 private:
  void computeTargets(const Batch& batch);
  void updateActorAndAlpha(const Batch& batch);
  void addCloningGrad(const Batch& batch);
  void drawNoise(int n);

  SquashedGaussian head_;
  nn::Mlp<Real> actor_;
  CriticEnsemble critics_;
  PolicyAverage average_;
  nn::Adam<Real> actor_opt_, alpha_opt_;
  Real log_alpha_ = 0, log_alpha_grad_ = 0;
  double target_entropy_ = 0;
  MatR eps_, action_, logp_, d_logp_;
  MatR q_data_, q_policy_, mode_, d_mode_;  // cloning
  VecR y_;
};

}  // namespace reach::rl
