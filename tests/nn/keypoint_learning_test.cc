// End to end: three float convolutions and a spatial soft-argmax, trained with Adam on the
// active kernel path, learn to report where a bright 3x3 square lies in noisy 16x16 images.
#include <gtest/gtest.h>

#include <vector>

#include "reach/common/rng.h"
#include "reach/nn/adam.h"
#include "reach/nn/conv2d.h"
#include "reach/nn/spatial_softargmax.h"

namespace reach::nn {
namespace {

using MatF = Mat<float>;

constexpr int kSide = 16, kBatch = 16, kChannels = 8;
constexpr Eigen::Index kPixels = kSide * kSide;

// Images of Gaussian noise (sigma 0.2) plus a square of +1; targets are the square's centre
// (u = column, v = row, in pixels).
void drawBatch(Rng& rng, MatF& images, MatF& centres) {
  for (int n = 0; n < kBatch; ++n) {
    const int row = static_cast<int>(rng.uniform(0, kSide - 2));
    const int col = static_cast<int>(rng.uniform(0, kSide - 2));
    auto image = images.middleCols(n * kPixels, kPixels);
    for (Eigen::Index p = 0; p < kPixels; ++p) image(0, p) = static_cast<float>(0.2 * rng.normal());
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) image(0, (row + i) * kSide + col + j) += 1.0f;
    }
    centres(0, n) = static_cast<float>(col + 1);
    centres(1, n) = static_cast<float>(row + 1);
  }
}

Conv2dShape same3x3(int cin, int cout) { return {cin, cout, 3, 1, 1, kSide, kSide}; }

SoftArgmaxOptions learntTemperature() {
  SoftArgmaxOptions o;
  o.learn_temperature = true;
  return o;
}

class KeypointNet {
 public:
  KeypointNet()
      : c1_(same3x3(1, kChannels)),
        c2_(same3x3(kChannels, kChannels)),
        c3_(same3x3(kChannels, 1)),
        head_(1, kSide, kSide, kBatch, learntTemperature()) {
    Rng rng(41);
    c1_.init(Init::kHe, rng);
    c2_.init(Init::kHe, rng);
    c3_.init(Init::kXavier, rng);
    std::vector<ParamView<float>> params;
    for (auto* layer : {&c1_, &c2_, &c3_}) {
      for (const auto& p : layer->params()) params.push_back(p);
    }
    for (const auto& p : head_.params()) params.push_back(p);
    opt_ = Adam<float>(params, {.lr = 3e-3});
  }

  const MatF& forward(const MatF& images) {
    c1_.forward(images, a1_, true);
    c2_.forward(a1_, a2_, true);
    c3_.forward(a2_, heat_);
    head_.forward(heat_, coords_);
    return coords_;
  }

  // One Adam step on the mean squared distance to the centres.
  void train(const MatF& images, const MatF& centres) {
    forward(images);
    for (auto* layer : {&c1_, &c2_, &c3_}) layer->zeroGrad();
    head_.zeroGrad();
    dcoords_ = (coords_ - centres) * (2.0f / kBatch);
    head_.backward(heat_, dcoords_, dheat_);
    MatRef<float> d2 = d2_, d1 = d1_;
    const ConstMatRef<float> a2 = a2_, a1 = a1_;
    c3_.backward(a2_, dheat_, &d2, &a2);
    c2_.backward(a1_, d2_, &d1, &a1);
    c1_.backward(images, d1_, nullptr);
    opt_.step();
  }

 private:
  Conv2d<float> c1_, c2_, c3_;
  SpatialSoftArgmax<float> head_;
  Adam<float> opt_;
  MatF a1_{kChannels, kPixels*kBatch}, a2_{kChannels, kPixels*kBatch};
  MatF heat_{1, kPixels*kBatch}, dheat_{1, kPixels*kBatch};
  MatF d1_{kChannels, kPixels*kBatch}, d2_{kChannels, kPixels*kBatch};
  MatF coords_{2, kBatch}, dcoords_{2, kBatch};
};

// Mean and worst distance in pixels over fresh batches.
std::pair<double, double> evaluate(KeypointNet& net, Rng& rng, int batches) {
  MatF images(1, kPixels * kBatch), centres(2, kBatch);
  double sum = 0.0, worst = 0.0;
  for (int k = 0; k < batches; ++k) {
    drawBatch(rng, images, centres);
    const MatF& coords = net.forward(images);
    for (int n = 0; n < kBatch; ++n) {
      const double d = (coords.col(n) - centres.col(n)).norm();
      sum += d;
      worst = std::max(worst, d);
    }
  }
  return {sum / (batches * kBatch), worst};
}

TEST(KeypointLearning, ConvNetWithSoftArgmaxFindsABrightSquareToAFifthOfAPixel) {
  KeypointNet net;
  Rng data(42), test_data(43);
  EXPECT_GT(evaluate(net, test_data, 4).first, 2.0);  // untrained: about the image centre
  MatF images(1, kPixels * kBatch), centres(2, kBatch);
  for (int step = 0; step < 400; ++step) {
    drawBatch(data, images, centres);
    net.train(images, centres);
  }
  const auto [mean, worst] = evaluate(net, test_data, 20);
  EXPECT_LT(mean, 0.2);
  EXPECT_LT(worst, 0.5);
}

}  // namespace
}  // namespace reach::nn
