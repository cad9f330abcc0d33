#pragma once
// SAC (Haarnoja et al. 2018, with automatic entropy tuning): tanh-squashed Gaussian actor,
// twin critics with Polyak targets, entropy coefficient either fixed or tuned toward a target
// entropy (default -dim(A)).
#include <optional>

#include "reach/nn/adam.h"
#include "reach/nn/keypoint_encoder.h"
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
  // The actor's frame encoder (config.pixel_bytes > 0), else nullptr.
  const nn::KeypointEncoder<Real>* pixelEncoder() const { return encoder_ ? &*encoder_ : nullptr; }
  // The critics' own frame encoder (pixel actors whose critics do not see the goal: a
  // symmetric agent), trained by the critics' loss; else nullptr.
  const nn::KeypointEncoder<Real>* criticEncoder() const {
    return critic_encoder_ ? &*critic_encoder_ : nullptr;
  }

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
  // The critics' state for the batch: criticState(), and the critic encoder's keypoints of
  // the samples' frames when there is one.
  ConstMatRef<Real> criticInput(const Batch& batch);
  void updateActorAndAlpha(const Batch& batch);
  void addCloningGrad(const Batch& batch);
  void drawNoise(int n);
  // The actor network's input for n columns: state, then (pixel actors) the keypoints of the
  // frames, frame(k) giving column k's.
  template <typename FrameOf>
  void setActorInput(nn::Mlp<Real>& net, const ConstMatRef<Real>& state, int n, FrameOf frame);

  SquashedGaussian head_;
  nn::Mlp<Real> actor_;
  std::optional<nn::KeypointEncoder<Real>> encoder_, critic_encoder_;
  nn::Adam<Real> encoder_opt_, critic_encoder_opt_;
  MatR critic_in_, d_critic_in_;  // the critics' state with the frames' keypoints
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
