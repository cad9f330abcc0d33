// Finite-difference checks of every analytic gradient, in double precision.
#include <gtest/gtest.h>

#include <functional>

#include "reach/rl/mlp.h"
#include "reach/rl/squashed_gaussian.h"

namespace reach::rl {
namespace {

using MatD = Mat<double>;

// Central differences of scalar f over every entry of x, compared with analytic.
double maxRelativeError(MatD& x, const MatD& analytic, const std::function<double()>& f) {
  const double h = 1e-6;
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

MatD randomMat(int r, int c, Rng& rng) {
  MatD m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = rng.normal();
  return m;
}

TEST(DenseGradient, WeightsBiasesAndInputsMatchFiniteDifferences) {
  Rng rng(1);
  Dense<double> layer(5, 4);
  layer.init(Init::kXavier, rng);
  layer.b = randomMat(4, 1, rng);
  MatD x = randomMat(5, 7, rng), c = randomMat(4, 7, rng), y(4, 7), dx(5, 7);
  auto loss = [&] {
    layer.forward(x, y);
    return (y.array() * c.array()).sum();
  };
  layer.zeroGrad();
  loss();
  MatRef<double> dxr = dx;
  layer.backward(x, c, &dxr);
  const MatD dW = layer.dW, db = layer.db;
  EXPECT_LT(maxRelativeError(layer.W, dW, loss), 1e-6);
  MatD b = layer.b;
  auto loss_b = [&] {
    layer.b = b;
    return loss();
  };
  EXPECT_LT(maxRelativeError(b, db, loss_b), 1e-6);
  EXPECT_LT(maxRelativeError(x, dx, loss), 1e-6);
}

TEST(DenseGradient, AccumulatesAcrossBackwardCalls) {
  Rng rng(2);
  Dense<double> layer(3, 2);
  layer.init(Init::kHe, rng);
  MatD x = randomMat(3, 4, rng), dy = randomMat(2, 4, rng);
  layer.zeroGrad();
  layer.backward(x, dy, nullptr);
  const MatD once = layer.dW;
  layer.backward(x, dy, nullptr);
  EXPECT_LT((layer.dW - 2 * once).norm(), 1e-12);
  EXPECT_GT(once.norm(), 0.1);
}

class ActivationGradient : public ::testing::TestWithParam<Activation> {};

TEST_P(ActivationGradient, MatchesFiniteDifferences) {
  Rng rng(3);
  // Keep ReLU inputs away from the kink where the derivative is undefined.
  MatD z = randomMat(6, 5, rng);
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    if (std::abs(z.data()[i]) < 0.05) z.data()[i] = 0.3;
  }
  const MatD c = randomMat(6, 5, rng);
  auto loss = [&] {
    MatD y = z;
    activate<double>(GetParam(), y);
    return (y.array() * c.array()).sum();
  };
  MatD y = z;
  activate<double>(GetParam(), y);
  MatD dz = c;
  activateBackward<double>(GetParam(), y, dz);
  EXPECT_LT(maxRelativeError(z, dz, loss), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(All, ActivationGradient,
                         ::testing::Values(Activation::kIdentity, Activation::kRelu,
                                           Activation::kTanh));

TEST(MlpGradient, AllParametersAndInputMatchFiniteDifferences) {
  Rng rng(4);
  for (Activation out : {Activation::kIdentity, Activation::kTanh}) {
    Mlp<double> net({5, 8, 6, 3}, Activation::kRelu, out, 9);
    net.init(rng);
    MatD x = randomMat(5, 9, rng);
    const MatD c = randomMat(3, 9, rng);
    auto loss = [&] {
      net.forward(x);
      return (net.output(9).array() * c.array()).sum();
    };
    loss();
    net.zeroGrad();
    net.gradOutput(9) = c;
    net.backward(9, true, true);
    const MatD dx = net.inputGrad(9);
    EXPECT_LT(maxRelativeError(x, dx, loss), 1e-6);
    for (int l = 0; l < net.numLayers(); ++l) {
      const MatD dW = net.layer(l).dW;
      MatD b = net.layer(l).b, db = net.layer(l).db;
      EXPECT_LT(maxRelativeError(net.layer(l).W, dW, loss), 1e-6) << "layer " << l;
      auto loss_b = [&] {
        net.layer(l).b = b;
        return loss();
      };
      EXPECT_LT(maxRelativeError(b, db, loss_b), 1e-6) << "layer " << l;
      net.layer(l).b = b;  // loss_b left the last perturbation in place
    }
  }
}

TEST(MlpGradient, InputOnlyBackwardLeavesParameterGradientsUntouched) {
  Rng rng(5);
  Mlp<double> net({4, 6, 1}, Activation::kRelu, Activation::kIdentity, 3);
  net.init(rng);
  net.forward(randomMat(4, 3, rng));
  net.zeroGrad();
  net.gradOutput(3).setOnes();
  net.backward(3, false, true);
  EXPECT_EQ(net.layer(0).dW.norm(), 0.0);
  EXPECT_GT(net.inputGrad(3).norm(), 0.0);
}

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
