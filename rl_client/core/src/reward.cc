#include "reach/rl/reward.h"

#include <cmath>

namespace reach::rl {

std::optional<RewardType> parseRewardType(std::string_view name) {
  if (name == "sparse") return RewardType::kSparse;
  if (name == "dense") return RewardType::kDense;
  if (name == "extra_dense" || name == "extra-dense") return RewardType::kExtraDense;
  return std::nullopt;
}

std::string_view rewardTypeName(RewardType type) {
  switch (type) {
    case RewardType::kSparse:
      return "sparse";
    case RewardType::kDense:
      return "dense";
    case RewardType::kExtraDense:
      return "extra_dense";
  }
  return "?";
}

double RewardFunction::operator()(double d) const {
  switch (type) {
    case RewardType::kSparse:
      return d < threshold ? 1.0 : 0.0;
    case RewardType::kDense:
      return d < threshold ? 1.0 : -d;
    case RewardType::kExtraDense:
      if (d < 0.5 * threshold) return 3.0;
      return d < threshold ? 1.0 : -d;
  }
  return 0.0;
}

namespace {

// r holds distances on entry, rewards on return; tau per sample.
void computeEach(RewardType type, const Eigen::Map<const VecR>& tau, Eigen::Map<VecR>& r,
                 Real* success) {
  const Eigen::Index n = r.size();
  if (success) Eigen::Map<VecR>(success, n) = (r.array() < tau.array()).cast<Real>();
  for (Eigen::Index j = 0; j < n; ++j) {
    const RewardFunction one{type, tau(j)};
    r(j) = static_cast<Real>(one(r(j)));
  }
}

}  // namespace

void RewardFunction::compute(const ConstMatRef<Real>& achieved, const ConstMatRef<Real>& desired,
                             Real* rewards, Real* success, const Real* thresholds) const {
  const Eigen::Index n = achieved.cols();
  Eigen::Map<VecR> r(rewards, n);
  r = (achieved - desired).colwise().norm().transpose();
  if (thresholds) {
    computeEach(type, Eigen::Map<const VecR>(thresholds, n), r, success);
    return;
  }
  const Real tau = static_cast<Real>(threshold);
  if (success) Eigen::Map<VecR>(success, n) = (r.array() < tau).cast<Real>();
  switch (type) {
    case RewardType::kSparse:
      r = (r.array() < tau).cast<Real>();
      break;
    case RewardType::kDense:
      r = (r.array() < tau).select(Real(1), -r);
      break;
    case RewardType::kExtraDense:
      r = (r.array() < Real(0.5) * tau).select(Real(3), (r.array() < tau).select(Real(1), -r));
      break;
  }
}

}  // namespace reach::rl
