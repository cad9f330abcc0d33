#pragma once
// TD3 (Fujimoto et al. 2018): twin critics, target policy smoothing with clipped noise, delayed
// actor and target updates. DDPG (Lillicrap et al. 2016) is the same update with one critic,
// no smoothing and no delay (makeDdpgConfig), plus a fraction of uniformly random actions.
#include "reach/nn/adam.h"
#include "reach/rl/critic_ensemble.h"
#include "reach/rl/off_policy.h"
#include "reach/rl/policy_average.h"

namespace reach::rl {

class Td3 final : public OffPolicyAgent {
 public:
  explicit Td3(const OffPolicyConfig& config);

  const nn::Mlp<Real>& actor() const { return actor_; }
  const nn::Mlp<Real>& critic(int i) const { return critics_.critic(i); }

 protected:
  void update(const Batch& batch) override;
  void policy(const ConstMatRef<Real>& input, bool deterministic, MatRef<Real> out) override;
  void setLearningRates(double actor_lr, double critic_lr) override;
  void saveModel(nn::BinaryWriter& w) const override;
  void loadModel(nn::BinaryReader& r) override;
  std::vector<const nn::Mlp<Real>*> networks() const override;
  CriticEnsemble& critics() override { return critics_; }

 private:
  void computeTargets(const Batch& batch);
  void updateActor(const Batch& batch);

  nn::Mlp<Real> actor_, actor_target_;
  nn::Adam<Real> actor_opt_;
  CriticEnsemble critics_;
  PolicyAverage average_;
  VecR y_;
};

// The paper's custom DDPG: TD3 machinery with a single critic, no target smoothing, no delay
// and 10 % random actions.
OffPolicyConfig makeDdpgConfig(OffPolicyConfig base);
std::unique_ptr<Td3> makeDdpg(const OffPolicyConfig& base);

}  // namespace reach::rl
