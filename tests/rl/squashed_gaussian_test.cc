// Finite-difference check of the squashed Gaussian policy head, in double precision.
#include "reach/rl/squashed_gaussian.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "finite_difference.h"
#include "reach/common/rng.h"

namespace reach::rl {
namespace {

using nn::test::MatD;
using nn::test::maxRelativeError;
using nn::test::randomMat;

TEST(SquashedGaussianGradient, LogProbAndActionMatchFiniteDifferences) {
  Rng rng(6);
  const int a = 3, n = 4;
  SquashedGaussian head;
  MatD raw = randomMat(2 * a, n, rng) * 0.7;
  const MatD eps = randomMat(a, n, rng);
  const MatD ca = randomMat(a, n, rng), cl = randomMat(1, n, rng);
  auto loss = [&] {
    MatD act(a, n), lp(1, n);
    head.sample<double>(raw, eps, act, lp);
    return (act.array() * ca.array()).sum() + (lp.array() * cl.array()).sum();
  };
  MatD act(a, n), lp(1, n), d_raw(2 * a, n);
  head.sample<double>(raw, eps, act, lp);
  head.backward<double>(raw, eps, act, ca, cl, d_raw);
  EXPECT_LT(maxRelativeError(raw, d_raw, loss), 1e-6);
}

TEST(SquashedGaussian, LogProbMatchesChangeOfVariables) {
  // One dimension: log N(u; mu, sigma) - log(1 - tanh(u)^2), computed independently.
  SquashedGaussian head;
  head.squash_eps = 0.0;
  MatD raw(2, 1), eps(1, 1), act(1, 1), lp(1, 1);
  raw << 0.3, -0.4;
  eps << 0.8;
  head.sample<double>(raw, eps, act, lp);
  const double ls = head.logStd(-0.4), sigma = std::exp(ls), u = 0.3 + sigma * 0.8;
  const double log_normal =
      -0.5 * std::pow((u - 0.3) / sigma, 2) - ls - 0.5 * std::log(2 * std::numbers::pi);
  EXPECT_NEAR(act(0, 0), std::tanh(u), 1e-12);
  EXPECT_NEAR(lp(0, 0), log_normal - std::log(1 - std::tanh(u) * std::tanh(u)), 1e-9);
}

}  // namespace
}  // namespace reach::rl
