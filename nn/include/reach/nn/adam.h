#pragma once
// Adam with bias correction (Kingma & Ba), over the parameter views of one or more networks.
// Moments live in one flat vector so the state saves and loads as a unit.
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "reach/nn/binary_io.h"
#include "reach/nn/gemm.h"
#include "reach/nn/param_view.h"
#include "reach/nn/simd_dispatch.h"
#include "reach/nn/tensor.h"

namespace reach::nn {

struct AdamConfig {
  double lr = 3e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
};

template <typename T>
class Adam {
 public:
  Adam() = default;
  Adam(std::vector<ParamView<T>> params, AdamConfig config)
      : params_(std::move(params)), config_(config) {
    Eigen::Index n = 0;
    for (const auto& p : params_) n += p.size;
    m_ = Vec<T>::Zero(n);
    v_ = Vec<T>::Zero(n);
  }

  void step() {
    ++t_;
    const T b1 = static_cast<T>(config_.beta1), b2 = static_cast<T>(config_.beta2);
    const double c1 = 1.0 - std::pow(config_.beta1, static_cast<double>(t_));
    const double c2 = 1.0 - std::pow(config_.beta2, static_cast<double>(t_));
    // Folding both corrections into the step size is algebraically the paper's update
    // except that eps is applied to the corrected second moment, as in PyTorch.
    const T step = static_cast<T>(config_.lr / c1);
    const T inv_sqrt_c2 = static_cast<T>(1.0 / std::sqrt(c2));
    const T eps = static_cast<T>(config_.eps);
    Eigen::Index off = 0;
    for (const auto& p : params_) {
      if constexpr (std::is_same_v<T, float>) {
        if (simd::useAvx2()) {
          avx2::adamStep(p.size, p.value, p.grad, m_.data() + off, v_.data() + off, b1, b2, step,
                         inv_sqrt_c2, eps);
          off += p.size;
          continue;
        }
      }
      Eigen::Map<Vec<T>> value(p.value, p.size), grad(p.grad, p.size);
      auto m = m_.segment(off, p.size);
      auto v = v_.segment(off, p.size);
      m = b1 * m + (T(1) - b1) * grad;
      v = b2 * v + (T(1) - b2) * grad.cwiseAbs2();
      value.array() -= step * m.array() / (v.array().sqrt() * inv_sqrt_c2 + eps);
      off += p.size;
    }
  }
  void setLearningRate(double lr) { config_.lr = lr; }
  std::int64_t steps() const { return t_; }

  void save(BinaryWriter& w) const {
    w.tag("adam");
    w.pod(t_);
    w.vector(m_);
    w.vector(v_);
  }
  void load(BinaryReader& r) {
    r.expectTag("adam");
    const auto t = r.pod<std::int64_t>();
    // Bounded so that the next ++t_ cannot overflow.
    if (t < 0 || t > (std::int64_t{1} << 62))
      r.fail("step count " + std::to_string(t) + " out of range");
    r.vector(m_);
    r.vector(v_);
    // v is a mean of squares: a negative one makes its square root NaN.
    if ((v_.array() < T(0)).any()) r.fail("a second moment is negative");
    t_ = t;
  }

 private:
  std::vector<ParamView<T>> params_;
  AdamConfig config_;
  Vec<T> m_, v_;
  std::int64_t t_ = 0;
};

}  // namespace reach::nn
