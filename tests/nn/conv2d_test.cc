// Conv2d against a direct convolution, its gradients against finite differences (double), and
// the float kernels of every dispatch path against double, over kernels 1/3/5, strides 1/2,
// padding 0-2, non-square maps, chunks that cut through samples and strided inputs.
#include "reach/nn/conv2d.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "finite_difference.h"
#include "reach/nn/simd_dispatch.h"
#include "simd_paths.h"
#include "temp_path.h"

namespace reach::nn {
namespace {

using test::MatD;
using test::maxRelativeError;
using test::randomMat;
using MatF = Mat<float>;
using VecD = Vec<double>;

// y = conv(x) + b (then ReLU) straight from the definition, for the layout conv2d.h documents.
MatD directConv(const Conv2dShape& s, const MatD& w, const VecD& b, const MatD& x, bool relu) {
  const Eigen::Index batch = x.cols() / s.inPixels();
  MatD y(s.out_channels, s.outPixels() * batch);
  for (Eigen::Index n = 0; n < batch; ++n) {
    for (int oy = 0; oy < s.outHeight(); ++oy) {
      for (int ox = 0; ox < s.outWidth(); ++ox) {
        for (int co = 0; co < s.out_channels; ++co) {
          double acc = b(co);
          for (int ky = 0; ky < s.kernel; ++ky) {
            for (int kx = 0; kx < s.kernel; ++kx) {
              const int iy = oy * s.stride - s.padding + ky, ix = ox * s.stride - s.padding + kx;
              if (iy < 0 || iy >= s.in_height || ix < 0 || ix >= s.in_width) continue;
              for (int ci = 0; ci < s.in_channels; ++ci) {
                acc += w(co, (ky * s.kernel + kx) * s.in_channels + ci) *
                       x(ci, n * s.inPixels() + iy * s.in_width + ix);
              }
            }
          }
          y(co, n * s.outPixels() + oy * s.outWidth() + ox) = relu ? std::max(acc, 0.0) : acc;
        }
      }
    }
  }
  return y;
}

struct Case {
  Conv2dShape shape;
  int batch;
  bool relu;        // fused ReLU on the output
  bool relu_below;  // input produced by a ReLU, its derivative fused into dx
};

std::ostream& operator<<(std::ostream& os, const Case& c) {
  const Conv2dShape& s = c.shape;
  return os << s.in_channels << "->" << s.out_channels << " k" << s.kernel << " s" << s.stride
            << " p" << s.padding << " " << s.in_height << "x" << s.in_width << " batch " << c.batch
            << (c.relu ? " relu" : "") << (c.relu_below ? " relu_below" : "");
}

Conv2dShape shape(int cin, int cout, int k, int stride, int pad, int h, int w) {
  return {cin, cout, k, stride, pad, h, w};
}

// Stride 1 computes dx by the gathering path, the others (and padded 1x1 kernels) by scatter.
std::vector<Case> gradientCases() {
  return {
      {shape(1, 2, 1, 1, 0, 5, 4), 2, false, false},  // pointwise: no patches
      {shape(3, 4, 1, 2, 0, 6, 5), 2, true, false},   // 1x1 at stride 2
      {shape(2, 3, 1, 1, 1, 4, 5), 2, false, true},   // 1x1 with padding
      {shape(3, 4, 3, 1, 1, 6, 5), 2, true, true},    // the encoder's inner layers
      {shape(3, 2, 3, 1, 0, 5, 8), 2, false, true},   // no padding
      {shape(2, 2, 3, 1, 2, 5, 4), 2, true, true},    // padding k-1, the most a gather takes
      {shape(1, 3, 3, 2, 0, 7, 6), 2, false, false},  // stride 2
      {shape(1, 2, 3, 2, 1, 8, 5), 3, true, true},    // stride 2, padded, three samples
      {shape(2, 3, 3, 2, 1, 6, 7), 2, false, true},   // stride 2, wider than high
      {shape(3, 2, 5, 1, 2, 6, 7), 2, true, false},   // 5x5
      {shape(3, 3, 5, 2, 2, 9, 7), 2, false, true},   // 5x5 at stride 2
      {shape(1, 2, 5, 2, 1, 7, 9), 2, false, false},  // 5x5 at stride 2, padding 1
  };
}

class Conv2dCase : public ::testing::TestWithParam<Case> {};

TEST_P(Conv2dCase, ForwardMatchesTheDirectConvolution) {
  const Case& c = GetParam();
  Rng rng(21);
  Conv2d<double> conv(c.shape);
  conv.init(Init::kHe, rng);
  conv.b = randomMat(c.shape.out_channels, 1, rng);
  const MatD x = randomMat(c.shape.in_channels, c.shape.inPixels() * c.batch, rng);
  MatD y(c.shape.out_channels, c.shape.outPixels() * c.batch);
  conv.forward(x, y, c.relu);
  EXPECT_LT((y - directConv(c.shape, conv.W, conv.b, x, c.relu)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST_P(Conv2dCase, GradientsMatchFiniteDifferences) {
  const Case& c = GetParam();
  Rng rng(22);
  Conv2d<double> conv(c.shape);
  conv.init(Init::kXavier, rng);
  conv.b = randomMat(c.shape.out_channels, 1, rng);
  MatD x0 = randomMat(c.shape.in_channels, c.shape.inPixels() * c.batch, rng);
  // Keep inputs that pass through a ReLU away from its kink.
  for (Eigen::Index i = 0; i < x0.size(); ++i) {
    if (std::abs(x0.data()[i]) < 0.05) x0.data()[i] = 0.3;
  }
  const MatD weights = randomMat(c.shape.out_channels, c.shape.outPixels() * c.batch, rng);
  MatD y(weights.rows(), weights.cols());
  auto input = [&] { return c.relu_below ? MatD(x0.cwiseMax(0.0)) : x0; };
  auto loss = [&] {
    conv.forward(input(), y, c.relu);
    return (y.array() * weights.array()).sum();
  };
  loss();
  conv.zeroGrad();
  const MatD x = input();
  // The output ReLU passes the upstream gradient where it let the value through.
  const MatD dy = c.relu ? MatD(weights.array() * (y.array() > 0).cast<double>()) : weights;
  MatD dx(x.rows(), x.cols());
  MatRef<double> dxr = dx;
  const ConstMatRef<double> below = x;
  conv.backward(x, dy, &dxr, c.relu_below ? &below : nullptr);
  const MatD dW = conv.dW, db = conv.db;
  EXPECT_LT(maxRelativeError(conv.W, dW, loss), 1e-6) << c;
  MatD b = conv.b;
  auto loss_b = [&] {
    conv.b = b;
    return loss();
  };
  EXPECT_LT(maxRelativeError(b, db, loss_b), 1e-6) << c;
  conv.b = b;
  EXPECT_LT(maxRelativeError(x0, dx, loss), 1e-6) << c;
  EXPECT_GT(dW.norm(), 0.1) << c;
}

INSTANTIATE_TEST_SUITE_P(Shapes, Conv2dCase, ::testing::ValuesIn(gradientCases()));

TEST(Conv2d, GradientsAccumulateUntilZeroGrad) {
  Rng rng(23);
  const Conv2dShape s = shape(2, 3, 3, 1, 1, 5, 4);
  Conv2d<double> conv(s);
  conv.init(Init::kHe, rng);
  const MatD x = randomMat(2, s.inPixels() * 2, rng), dy = randomMat(3, s.outPixels() * 2, rng);
  conv.zeroGrad();
  conv.backward(x, dy, nullptr);
  const MatD once = conv.dW;
  const VecD db_once = conv.db;
  conv.backward(x, dy, nullptr);
  EXPECT_LT((conv.dW - 2 * once).norm(), 1e-12);
  EXPECT_LT((conv.db - 2 * db_once).norm(), 1e-12);
  conv.zeroGrad();
  EXPECT_EQ(conv.dW.norm() + conv.db.norm(), 0.0);
}

using test::availablePaths;
using test::PathGuard;

// Worst difference relative to the reference's largest entry.
double relativeDiff(const MatF& got, const MatD& want) {
  return (got.cast<double>() - want).cwiseAbs().maxCoeff() /
         std::max(1.0, want.cwiseAbs().maxCoeff());
}

// Shapes that give full and edge GEMM tiles (out channels 16, 32, 19, 5), chunks that end
// inside a sample (the first two), a pointwise layer and a strided (row-block) input.
std::vector<Case> pathCases() {
  return {
      {shape(3, 16, 3, 2, 1, 40, 40), 5, true, false},
      {shape(16, 32, 3, 1, 1, 12, 10), 4, true, true},
      {shape(5, 19, 5, 2, 2, 11, 9), 3, false, true},
      {shape(8, 5, 1, 1, 0, 7, 6), 2, true, true},
      {shape(3, 32, 5, 2, 2, 13, 17), 2, false, false},
  };
}

void expectPathAgreement(const Case& c, bool strided_input) {
  Rng rng(24);
  const Conv2dShape& s = c.shape;
  Conv2d<double> ref(s);
  ref.init(Init::kHe, rng);
  ref.b = randomMat(s.out_channels, 1, rng);
  const Eigen::Index in_cols = s.inPixels() * c.batch, out_cols = s.outPixels() * c.batch;
  // The strided case reads x as the top rows of a taller block (column stride > channels).
  const MatD tall = randomMat(s.in_channels + (strided_input ? 3 : 0), in_cols, rng);
  MatD x = tall.topRows(s.in_channels);
  if (c.relu_below) x = x.cwiseMax(0.0);
  const MatD dy = randomMat(s.out_channels, out_cols, rng);
  MatD y(s.out_channels, out_cols), dx(s.in_channels, in_cols);
  ref.forward(x, y, c.relu);
  MatRef<double> dxr = dx;
  const ConstMatRef<double> below_d = x;
  ref.zeroGrad();
  ref.backward(x, dy, &dxr, c.relu_below ? &below_d : nullptr);
  for (simd::Path path : availablePaths()) {
    PathGuard guard(path);
    Conv2d<float> conv(s);
    conv.W = ref.W.cast<float>();
    conv.b = ref.b.cast<float>();
    MatF tall_f = tall.cast<float>();
    tall_f.topRows(s.in_channels) = x.cast<float>();
    const ConstMatRef<float> xf = tall_f.topRows(s.in_channels);
    MatF yf(s.out_channels, out_cols), dxf(s.in_channels, in_cols);
    conv.forward(xf, yf, c.relu);
    MatRef<float> dxfr = dxf;
    const MatF below_f = x.cast<float>();
    const ConstMatRef<float> below = below_f;
    conv.zeroGrad();
    conv.backward(xf, dy.cast<float>(), &dxfr, c.relu_below ? &below : nullptr);
    const char* name = simd::pathName(path);
    EXPECT_LT(relativeDiff(yf, y), 1e-5) << name << " " << c;
    EXPECT_LT(relativeDiff(conv.dW, ref.dW), 1e-5) << name << " " << c;
    EXPECT_LT(relativeDiff(conv.db, ref.db), 1e-5) << name << " " << c;
    EXPECT_LT(relativeDiff(dxf, dx), 1e-5) << name << " " << c;
  }
}

TEST(Conv2dKernels, FloatMatchesDoubleOnEveryPath) {
  for (const Case& c : pathCases()) expectPathAgreement(c, false);
}

TEST(Conv2dKernels, FloatMatchesDoubleOnEveryPathWithAStridedInput) {
  for (const Case& c : pathCases()) expectPathAgreement(c, true);
}

TEST(Conv2d, SaveLoadRoundTripAndShapeCheck) {
  Rng rng(25);
  const Conv2dShape s = shape(3, 4, 3, 2, 1, 9, 8);
  Conv2d<float> a(s), b(s);
  a.init(Init::kHe, rng);
  a.b.setConstant(0.25f);
  BinaryWriter w;
  a.save(w);
  BinaryReader r(w.bytes());
  b.load(r);
  EXPECT_TRUE(r.atEnd());
  EXPECT_EQ(a.W, b.W);
  EXPECT_EQ(a.b, b.b);
  Conv2d<float> other(shape(3, 4, 3, 1, 1, 9, 8));
  BinaryReader r2(w.bytes());
  EXPECT_THROW(other.load(r2), std::runtime_error);
  const std::string path = test::tempPath("conv.bin");
  saveBytes(path, w.bytes());
  BinaryReader r3(loadBytes(path));
  Conv2d<float> c(s);
  c.load(r3);
  EXPECT_EQ(a.W, c.W);
  std::filesystem::remove(path);
}

TEST(Conv2d, RejectsMismatchedShapes) {
  EXPECT_THROW(Conv2d<double>(shape(1, 1, 5, 1, 0, 4, 8)), std::invalid_argument);
  EXPECT_THROW(Conv2d<double>(shape(1, 1, 3, 0, 0, 4, 8)), std::invalid_argument);
  const Conv2dShape s = shape(2, 3, 3, 1, 1, 4, 5);
  Conv2d<double> conv(s);
  MatD y(3, 20);
  EXPECT_THROW(conv.forward(MatD::Zero(2, 21), y), std::invalid_argument);
  EXPECT_THROW(conv.forward(MatD::Zero(3, 20), y), std::invalid_argument);
  MatD y2(3, 40);
  EXPECT_THROW(conv.forward(MatD::Zero(2, 20), y2), std::invalid_argument);
  EXPECT_EQ(conv.params().size(), 2u);
  EXPECT_EQ(conv.numParams(), 3 * 18 + 3);
}

}  // namespace
}  // namespace reach::nn
