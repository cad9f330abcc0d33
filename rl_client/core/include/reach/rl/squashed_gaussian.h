#pragma once
// SAC's tanh-squashed diagonal Gaussian policy head. The actor network outputs 2A rows per
// sample: A means, then A unbounded values mapped smoothly into [log_std_min, log_std_max]
// (CleanRL's tanh rescaling, which keeps gradients alive at the bounds unlike clamping).
// Sampling is reparameterised (u = mu + sigma * eps), so gradients flow through eps fixed.
#include <cmath>
#include <numbers>

#include "reach/rl/nn_types.h"

namespace reach::rl {

struct SquashedGaussian {
  double log_std_min = -5.0;
  double log_std_max = 2.0;
  // Keeps log(1 - tanh^2) finite when the action saturates.
  double squash_eps = 1e-6;

  // raw: 2A x B; eps: A x B standard normals; writes action (A x B) and log-prob (1 x B).
  template <typename T>
  void sample(const ConstMatRef<T>& raw, const ConstMatRef<T>& eps, MatRef<T> action,
              MatRef<T> logp) const {
    const Eigen::Index a = eps.rows();
    const T half_log_2pi = static_cast<T>(0.5 * std::log(2.0 * std::numbers::pi));
    for (Eigen::Index j = 0; j < eps.cols(); ++j) {
      T lp = 0;
      for (Eigen::Index i = 0; i < a; ++i) {
        const T ls = logStd<T>(raw(a + i, j));
        const T act = std::tanh(raw(i, j) + std::exp(ls) * eps(i, j));
        action(i, j) = act;
        lp += T(-0.5) * eps(i, j) * eps(i, j) - ls - half_log_2pi -
              std::log(T(1) - act * act + static_cast<T>(squash_eps));
      }
      logp(0, j) = lp;
    }
  }

  // Given dL/d(action) and dL/d(logp) for the sample drawn with eps, writes dL/d(raw).
  template <typename T>
  void backward(const ConstMatRef<T>& raw, const ConstMatRef<T>& eps, const ConstMatRef<T>& action,
                const ConstMatRef<T>& d_action, const ConstMatRef<T>& d_logp,
                MatRef<T> d_raw) const {
    const Eigen::Index a = eps.rows();
    const T half_range = static_cast<T>(0.5 * (log_std_max - log_std_min));
    for (Eigen::Index j = 0; j < eps.cols(); ++j) {
      const T gl = d_logp(0, j);
      for (Eigen::Index i = 0; i < a; ++i) {
        const T act = action(i, j);
        const T one_minus = T(1) - act * act;
        const T du = d_action(i, j) * one_minus +
                     gl * T(2) * act * one_minus / (one_minus + static_cast<T>(squash_eps));
        const T t = std::tanh(raw(a + i, j));
        const T sigma = std::exp(logStd<T>(raw(a + i, j)));
        d_raw(i, j) = du;
        d_raw(a + i, j) = (du * sigma * eps(i, j) - gl) * half_range * (T(1) - t * t);
      }
    }
  }

  // The noise-free action used for evaluation: tanh(mean).
  template <typename T>
  void mode(const ConstMatRef<T>& raw, MatRef<T> action) const {
    action = raw.topRows(action.rows()).array().tanh();
  }

  template <typename T>
  T logStd(T raw) const {
    return static_cast<T>(log_std_min) +
           static_cast<T>(0.5 * (log_std_max - log_std_min)) * (std::tanh(raw) + T(1));
  }
};

}  // namespace reach::rl
