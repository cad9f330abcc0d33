#pragma once
// The paper's goal rewards, vectorised over a batch of (achieved, desired) goal columns so HER
// can recompute rewards for relabelled goals in one pass.
#include <optional>
#include <string_view>

#include "reach/rl/nn_types.h"

namespace reach::rl {

enum class RewardType { kSparse, kDense, kExtraDense };

std::optional<RewardType> parseRewardType(std::string_view name);
std::string_view rewardTypeName(RewardType type);

struct RewardFunction {
  RewardType type = RewardType::kDense;
  double threshold = 0.2;  // metres

  // sparse: 1 if d < tau else 0; dense: 1 if d < tau else -d;
  // extra dense: 3 if d < tau/2, 1 if d < tau, else -d.
  double operator()(double distance) const;
  // achieved, desired: goal_dim x B. Writes B rewards and, if given, B success flags (d < tau),
  // with tau = threshold, or per sample from thresholds when given.
  void compute(const ConstMatRef<Real>& achieved, const ConstMatRef<Real>& desired, Real* rewards,
               Real* success = nullptr, const Real* thresholds = nullptr) const;
};

}  // namespace reach::rl
