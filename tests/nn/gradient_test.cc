// Finite-difference checks of the dense layer, activation and MLP gradients, in double precision.
#include <gtest/gtest.h>

#include "finite_difference.h"
#include "reach/nn/mlp.h"

namespace reach::nn {
namespace {

using test::MatD;
using test::maxRelativeError;
using test::randomMat;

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

}  // namespace
}  // namespace reach::nn
