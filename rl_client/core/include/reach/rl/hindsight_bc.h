#pragma once
// Q-filtered behaviour cloning on replayed actions (Nair et al. 2018, "Overcoming Exploration
// in RL with Demonstrations", with hindsight relabelling as the demonstrator). A replayed
// transition whose goal HER replaced by the achieved one is an exact demonstration: that
// action reaches that goal. Where the critics rate the replayed action above the policy's
// own, the actor is also pulled toward it. An actor that follows only the critic's local
// gradient stays on the branch of the inverse kinematics it started on; this term lets it
// jump to a branch that random exploration found (e.g. the wrist turned sideways to reach
// beside the base).
#include "reach/rl/nn_types.h"

namespace reach::rl {

// grad += d/d(pred) of (weight / b) * sum_j [q_data_j > q_policy_j] * ||pred_j - data_j||^2,
// for b = pred.cols() samples. Returns how many samples passed the filter.
inline int addFilteredCloningGrad(Real weight, const ConstMatRef<Real>& q_data,
                                  const ConstMatRef<Real>& q_policy, const ConstMatRef<Real>& pred,
                                  const ConstMatRef<Real>& data, MatRef<Real> grad) {
  const Eigen::Index b = pred.cols();
  const Real scale = Real(2) * weight / static_cast<Real>(b);
  int kept = 0;
  for (Eigen::Index j = 0; j < b; ++j) {
    if (!(q_data(0, j) > q_policy(0, j))) continue;
    ++kept;
    grad.col(j) += scale * (pred.col(j) - data.col(j));
  }
  return kept;
}

}  // namespace reach::rl
