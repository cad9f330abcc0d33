// Central-difference gradient checks in double precision, shared by the layer tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>

#include "reach/common/rng.h"
#include "reach/nn/tensor.h"

namespace reach::nn::test {

using MatD = Mat<double>;

// Central differences (step h) of scalar f over every entry of x, compared with analytic; the
// worst relative error (relative to at least 1e-3, so entries near zero compare absolutely).
inline double maxRelativeError(MatD& x, const MatD& analytic, const std::function<double()>& f,
                               double h = 1e-6) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double saved = x.data()[i];
    x.data()[i] = saved + h;
    const double up = f();
    x.data()[i] = saved - h;
    const double down = f();
    x.data()[i] = saved;
    const double numeric = (up - down) / (2 * h);
    const double a = analytic.data()[i];
    const double denom = std::max({std::abs(numeric), std::abs(a), 1e-3});
    worst = std::max(worst, std::abs(numeric - a) / denom);
  }
  return worst;
}

// Standard normal entries.
inline MatD randomMat(Eigen::Index r, Eigen::Index c, Rng& rng) {
  MatD m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = rng.normal();
  return m;
}

}  // namespace reach::nn::test
