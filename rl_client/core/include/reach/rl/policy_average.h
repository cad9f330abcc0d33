#pragma once
// A Polyak (exponential moving) average of an actor's parameters, for deterministic actions
// (evaluation and the curriculum's evaluations). An actor trained on a sparse critic keeps
// jittering from batch to batch by more than the precision asked for; the average removes
// that noise without slowing what the live actor learns, which still explores and trains.
// Measured on the default experiment (seeds 1/2/3): avg d 0.0226/0.0258/0.0249 m without,
// 0.0180/0.0227/0.0234 m with factor 0.002.
#include <optional>

#include "reach/nn/binary_io.h"
#include "reach/nn/mlp.h"
#include "reach/rl/nn_types.h"

namespace reach::rl {

class PolicyAverage {
 public:
  // factor 0: off (deterministic actions come from the live actor).
  PolicyAverage(const nn::Mlp<Real>& actor, double factor) : factor_(static_cast<Real>(factor)) {
    if (factor > 0) average_.emplace(actor);
  }
  // Call after init() of the actor: the average starts as a copy.
  void reset(const nn::Mlp<Real>& actor) {
    if (average_) average_->copyParamsFrom(actor);
  }
  // After each actor step: average = factor * actor + (1 - factor) * average.
  void update(const nn::Mlp<Real>& actor) {
    if (average_) average_->polyakFrom(actor, factor_);
  }
  // The network deterministic actions come from.
  nn::Mlp<Real>& deterministic(nn::Mlp<Real>& actor) { return average_ ? *average_ : actor; }

  void save(nn::BinaryWriter& w) const {
    if (average_) average_->save(w);
  }
  void load(nn::BinaryReader& r) {
    if (average_) average_->load(r);
  }
  void appendNetworks(std::vector<const nn::Mlp<Real>*>& nets) const {
    if (average_) nets.push_back(&*average_);
  }

 private:
  Real factor_;
  std::optional<nn::Mlp<Real>> average_;
};

}  // namespace reach::rl
