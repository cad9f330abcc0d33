// SpatialSoftArgmax: coordinates on known maps, and every gradient (heat logits, learnt
// temperature, attention-weighted readout into heat and features) against finite differences.
#include "reach/nn/spatial_softargmax.h"

#include <gtest/gtest.h>

#include "finite_difference.h"

namespace reach::nn {
namespace {

using test::MatD;
using test::maxRelativeError;
using test::randomMat;

TEST(SpatialSoftArgmax, APeakReportsItsCellInTheGridsUnits) {
  // A 5x7 map at stride 2 of an image whose pixel centres are 0, 1, ...: cell (i, j) covers
  // image pixels 2j..2j+1, centred at u = 0.5 + 2j.
  const SoftArgmaxOptions options{.grid = {.u0 = 0.5, .v0 = 0.5, .du = 2, .dv = 2}};
  SpatialSoftArgmax<double> layer(2, 5, 7, 1, options);
  MatD heat = MatD::Zero(2, 35);
  heat(0, 3 * 7 + 4) = 1000.0;  // channel 0: row 3, col 4; logits this large must not overflow
  heat(1, 0) = -1000.0;         // channel 1: flat but for a hole
  MatD coords(4, 1);
  layer.forward(heat, coords);
  EXPECT_NEAR(coords(0, 0), 0.5 + 2 * 4, 1e-9);
  EXPECT_NEAR(coords(1, 0), 0.5 + 2 * 3, 1e-9);
  // The flat channel: the mean over the 34 other cells (u sums to 227.5, v to 157.5 over all).
  EXPECT_NEAR(coords(2, 0), (227.5 - 0.5) / 34, 1e-9);
  EXPECT_NEAR(coords(3, 0), (157.5 - 0.5) / 34, 1e-9);
  const auto a = layer.attention(1);
  EXPECT_NEAR(a.row(0).sum(), 1.0, 1e-12);
  EXPECT_NEAR(a.row(1).sum(), 1.0, 1e-12);
  EXPECT_NEAR(a(1, 0), 0.0, 1e-12);
}

TEST(SpatialSoftArgmax, AFlatMapReportsTheCentreAndEachSampleIsItsOwn) {
  SpatialSoftArgmax<double> layer(1, 4, 6, 2);
  MatD heat = MatD::Zero(1, 48);
  heat(0, 24 + 2 * 6 + 5) = 50.0;  // sample 1: row 2, col 5
  MatD coords(2, 2);
  layer.forward(heat, coords);
  EXPECT_NEAR(coords(0, 0), 2.5, 1e-12);
  EXPECT_NEAR(coords(1, 0), 1.5, 1e-12);
  EXPECT_NEAR(coords(0, 1), 5.0, 1e-9);
  EXPECT_NEAR(coords(1, 1), 2.0, 1e-9);
}

// loss = <coords, c> (+ <readout(F), cr>), checked for dheat, dlog_beta and dF.
void checkGradients(bool learn_temperature, bool with_readout) {
  Rng rng(31);
  const int channels = 3, h = 4, w = 5, batch = 2;
  const SoftArgmaxOptions options{.grid = {.u0 = -1.0, .v0 = -2.25, .du = 0.5, .dv = 1.5},
                                  .inverse_temperature = 1.7,
                                  .learn_temperature = learn_temperature};
  SpatialSoftArgmax<double> layer(channels, h, w, batch, options);
  layer.log_beta += 0.3 * randomMat(channels, 1, rng);
  MatD heat = randomMat(channels, h * w * batch, rng);
  MatD features = randomMat(channels, h * w * batch, rng);
  const MatD c = randomMat(2 * channels, batch, rng), cr = randomMat(channels, batch, rng);
  MatD coords(2 * channels, batch), r(channels, batch);
  auto loss = [&] {
    layer.forward(heat, coords);
    double l = (coords.array() * c.array()).sum();
    if (with_readout) {
      layer.readout(features, r);
      l += (r.array() * cr.array()).sum();
    }
    return l;
  };
  loss();
  layer.zeroGrad();
  MatD dheat(heat.rows(), heat.cols()), dfeatures(features.rows(), features.cols());
  if (with_readout) {
    MatRef<double> df = dfeatures;
    layer.readoutBackward(features, cr, &df);
  }
  layer.backward(heat, c, dheat);
  // A larger step than the default: the loss's rounding over 1e-6 nears the tolerance
  // (the differences converge as h^2 down to 1e-5).
  EXPECT_LT(maxRelativeError(heat, dheat, loss, 1e-5), 1e-6);
  if (with_readout) {
    EXPECT_LT(maxRelativeError(features, dfeatures, loss), 1e-6);
  }
  if (learn_temperature) {
    ASSERT_EQ(layer.params().size(), 1u);
    MatD log_beta = layer.log_beta, dlog_beta = layer.dlog_beta;
    auto loss_t = [&] {
      layer.log_beta = log_beta;
      return loss();
    };
    EXPECT_LT(maxRelativeError(log_beta, dlog_beta, loss_t), 1e-6);
    EXPECT_GT(dlog_beta.norm(), 1e-3);
  } else {
    EXPECT_TRUE(layer.params().empty());
  }
}

TEST(SpatialSoftArgmaxGradient, HeatMatchesFiniteDifferences) { checkGradients(false, false); }

TEST(SpatialSoftArgmaxGradient, TemperatureMatchesFiniteDifferences) {
  checkGradients(true, false);
}

TEST(SpatialSoftArgmaxGradient, ReadoutIntoHeatFeaturesAndTemperature) {
  checkGradients(true, true);
}

TEST(SpatialSoftArgmax, ReadoutNeedsTheForwardOfItsBatch) {
  SpatialSoftArgmax<float> layer(2, 3, 3, 4);
  Mat<float> f = Mat<float>::Zero(2, 18), r(2, 2);
  EXPECT_THROW(layer.readout(f, r), std::logic_error);
  Mat<float> coords(4, 2);
  layer.forward(f, coords);
  layer.readout(f, r);
  Mat<float> too_many = Mat<float>::Zero(2, 45), coords5(4, 5);
  EXPECT_THROW(layer.forward(too_many, coords5), std::invalid_argument);
}

}  // namespace
}  // namespace reach::nn
