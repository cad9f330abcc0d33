// The float layer kernels (forward with bias/ReLU, parameter and input gradients, Adam) on
// every dispatch path this CPU has, against plain loops in double, over shapes that exercise
// full tiles, every edge tile and non-contiguous column blocks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

#include "reach/nn/adam.h"
#include "reach/nn/dense.h"
#include "reach/nn/mlp.h"
#include "reach/nn/simd_dispatch.h"
#include "simd_paths.h"

namespace reach::nn {
namespace {

using MatD = Mat<double>;
using MatF = Mat<float>;

using test::availablePaths;
using test::PathGuard;

// Entries in [-1, 1], about a third of them negative enough to exercise the ReLU.
MatF randomMat(Eigen::Index r, Eigen::Index c, Rng& rng) {
  MatF m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.uniform(-1, 1));
  return m;
}

MatD toDouble(const MatF& m) { return m.cast<double>(); }

// Float results of sums of k products of values in [-1, 1] are accurate to a few ulps of k.
double tolerance(Eigen::Index k) { return 1e-6 * static_cast<double>(k + 4); }

double maxAbsDiff(const MatF& got, const MatD& want) {
  return (got.cast<double>() - want).cwiseAbs().maxCoeff();
}

struct Shape {
  int out, in, batch;
};

std::vector<Shape> shapes() {
  std::vector<Shape> s;
  for (int out : {1, 3, 8, 12, 15, 16, 17, 21, 33, 64, 256}) {
    for (int in : {1, 5, 12, 15, 21, 64, 256}) {
      for (int batch : {1, 2, 7, 64, 65, 256}) {
        // The full cross product is slow under a debugger; keep every edge size but skip the
        // largest combinations except the ones the agents use.
        if (out * in * batch > 256 * 64 * 64 && !(out == 256 && (in == 256 || in == 21))) continue;
        s.push_back({out, in, batch});
      }
    }
  }
  return s;
}

std::string describe(simd::Path path, const Shape& s) {
  return std::string(simd::pathName(path)) + " out=" + std::to_string(s.out) +
         " in=" + std::to_string(s.in) + " batch=" + std::to_string(s.batch);
}

// Embeds a (rows x cols) block in a taller, wider buffer so leading dimensions differ from the
// row count, as they do for Mlp's max-batch buffers and the critic's input rows.
struct Padded {
  MatF storage;
  Eigen::Block<MatF> block;
  Padded(Eigen::Index rows, Eigen::Index cols, float fill)
      : storage(MatF::Constant(rows + 3, cols + 2, fill)), block(storage.block(1, 1, rows, cols)) {}
};

TEST(Kernels, ForwardMatchesLoopsWithBiasAndRelu) {
  Rng rng(11);
  for (simd::Path path : availablePaths()) {
    PathGuard guard(path);
    for (const Shape& s : shapes()) {
      Dense<float> layer(s.in, s.out);
      layer.W = randomMat(s.out, s.in, rng);
      layer.b = randomMat(s.out, 1, rng);
      const MatF x = randomMat(s.in, s.batch, rng);
      MatD want(s.out, s.batch);
      for (int i = 0; i < s.out; ++i) {
        for (int j = 0; j < s.batch; ++j) {
          double acc = layer.b(i);
          for (int p = 0; p < s.in; ++p) acc += double(layer.W(i, p)) * double(x(p, j));
          want(i, j) = acc;
        }
      }
      for (bool relu : {false, true}) {
        Padded y(s.out, s.batch, 7.0f);
        layer.forward(x, y.block, relu);
        const MatD expect = relu ? MatD(want.cwiseMax(0.0)) : want;
        ASSERT_LT(maxAbsDiff(y.block, expect), tolerance(s.in)) << describe(path, s);
        // Nothing outside the block may be written.
        ASSERT_EQ((y.storage.col(0).array() != 7.0f).count(), 0) << describe(path, s);
        ASSERT_EQ((y.storage.row(0).array() != 7.0f).count(), 0) << describe(path, s);
        ASSERT_EQ((y.storage.bottomRows(2).array() != 7.0f).count(), 0) << describe(path, s);
        ASSERT_EQ((y.storage.rightCols(1).array() != 7.0f).count(), 0) << describe(path, s);
      }
    }
  }
}

TEST(Kernels, ParameterGradientsAccumulateLikeLoops) {
  Rng rng(12);
  for (simd::Path path : availablePaths()) {
    PathGuard guard(path);
    for (const Shape& s : shapes()) {
      Dense<float> layer(s.in, s.out);
      const MatF x = randomMat(s.in, s.batch, rng);
      Padded dy(s.out, s.batch, 0.0f);
      dy.block = randomMat(s.out, s.batch, rng);
      const MatF dw0 = randomMat(s.out, s.in, rng), db0 = randomMat(s.out, 1, rng);
      layer.dW = dw0;
      layer.db = db0;
      MatD want_dw = toDouble(dw0), want_db = toDouble(db0);
      for (int i = 0; i < s.out; ++i) {
        for (int p = 0; p < s.batch; ++p) {
          want_db(i) += dy.block(i, p);
          for (int j = 0; j < s.in; ++j) want_dw(i, j) += double(dy.block(i, p)) * double(x(j, p));
        }
      }
      layer.backward(x, dy.block, nullptr);
      ASSERT_LT(maxAbsDiff(layer.dW, want_dw), tolerance(s.batch)) << describe(path, s);
      ASSERT_LT(maxAbsDiff(layer.db, want_db), tolerance(s.batch)) << describe(path, s);
    }
  }
}

TEST(Kernels, InputGradientsMatchLoopsWithAndWithoutReluMask) {
  Rng rng(13);
  for (simd::Path path : availablePaths()) {
    PathGuard guard(path);
    for (const Shape& s : shapes()) {
      Dense<float> layer(s.in, s.out);
      layer.W = randomMat(s.out, s.in, rng);
      const MatF dy = randomMat(s.out, s.batch, rng);
      MatF below = randomMat(s.in, s.batch, rng).cwiseMax(0.0f);  // a ReLU output
      MatD want(s.in, s.batch);
      for (int i = 0; i < s.in; ++i) {
        for (int j = 0; j < s.batch; ++j) {
          double acc = 0;
          for (int p = 0; p < s.out; ++p) acc += double(layer.W(p, i)) * double(dy(p, j));
          want(i, j) = acc;
        }
      }
      Padded dx(s.in, s.batch, 7.0f);
      layer.backwardInput(dy, dx.block);
      ASSERT_LT(maxAbsDiff(dx.block, want), tolerance(s.out)) << describe(path, s);
      const ConstMatRef<float> mask = below;
      layer.backwardInput(dy, dx.block, &mask);
      const MatD masked = (below.array() > 0.0f).select(want, 0.0);
      ASSERT_LT(maxAbsDiff(dx.block, masked), tolerance(s.out)) << describe(path, s);
      ASSERT_EQ((below.array() <= 0.0f && dx.block.array() != 0.0f).count(), 0)
          << describe(path, s);
      ASSERT_EQ((dx.storage.col(0).array() != 7.0f).count(), 0) << describe(path, s);
      ASSERT_EQ((dx.storage.bottomRows(2).array() != 7.0f).count(), 0) << describe(path, s);
    }
  }
}

TEST(Kernels, AdamMatchesTheFormulaInDouble) {
  Rng rng(14);
  for (simd::Path path : availablePaths()) {
    PathGuard guard(path);
    for (int n : {1, 7, 8, 9, 31, 1000}) {
      Vec<float> x = randomMat(n, 1, rng), g(n);
      const Vec<float> x0 = x;
      Vec<double> xd = x.cast<double>(), m = Vec<double>::Zero(n), v = Vec<double>::Zero(n);
      const AdamConfig cfg{.lr = 1e-2};
      Adam<float> opt({{x.data(), g.data(), n}}, cfg);
      for (int t = 1; t <= 5; ++t) {
        // One sign throughout, so every step moves each parameter by about lr.
        g = randomMat(n, 1, rng).cwiseAbs().array() + 0.1f;
        opt.step();
        for (int i = 0; i < n; ++i) {
          m(i) = cfg.beta1 * m(i) + (1 - cfg.beta1) * g(i);
          v(i) = cfg.beta2 * v(i) + (1 - cfg.beta2) * double(g(i)) * g(i);
          const double mh = m(i) / (1 - std::pow(cfg.beta1, t));
          const double vh = v(i) / (1 - std::pow(cfg.beta2, t));
          xd(i) -= cfg.lr * mh / (std::sqrt(vh) + cfg.eps);
        }
      }
      EXPECT_LT((x.cast<double>() - xd).cwiseAbs().maxCoeff(), 1e-5)
          << simd::pathName(path) << " n=" << n;
      EXPECT_GT((x0 - x).minCoeff(), 3e-2);
    }
  }
}

// A whole float network (fused ReLU forward and backward) against the same network in double.
TEST(Kernels, FloatMlpMatchesDoubleMlpOnEveryPath) {
  const std::vector<int> widths{21, 64, 33, 7};
  const int batch = 19;
  Rng rng(15);
  Mlp<double> ref(widths, Activation::kRelu, Activation::kTanh, batch);
  ref.init(rng);
  const MatD x = toDouble(randomMat(widths.front(), batch, rng));
  const MatD c = toDouble(randomMat(widths.back(), batch, rng));
  ref.forward(x);
  ref.zeroGrad();
  ref.gradOutput(batch) = c;
  ref.backward(batch, true, true);
  for (simd::Path path : availablePaths()) {
    PathGuard guard(path);
    Mlp<float> net(widths, Activation::kRelu, Activation::kTanh, batch);
    for (int l = 0; l < net.numLayers(); ++l) {
      net.layer(l).W = ref.layer(l).W.cast<float>();
      net.layer(l).b = ref.layer(l).b.cast<float>();
    }
    net.forward(x.cast<float>());
    EXPECT_LT(maxAbsDiff(net.output(batch), ref.output(batch)), 1e-4) << simd::pathName(path);
    net.zeroGrad();
    net.gradOutput(batch) = c.cast<float>();
    net.backward(batch, true, true);
    EXPECT_LT(maxAbsDiff(net.inputGrad(batch), ref.inputGrad(batch)), 1e-4) << simd::pathName(path);
    for (int l = 0; l < net.numLayers(); ++l) {
      EXPECT_LT(maxAbsDiff(net.layer(l).dW, ref.layer(l).dW), 1e-4)
          << simd::pathName(path) << " layer " << l;
      EXPECT_LT(maxAbsDiff(net.layer(l).db, ref.layer(l).db), 1e-4)
          << simd::pathName(path) << " layer " << l;
    }
    EXPECT_GT(net.layer(0).dW.norm(), 0.1);
  }
}

// The layer's four products and Adam, through the AVX2 path at the given register width.
struct KernelResults {
  MatF y, dw, db, dx, dx_masked, x_adam;
};

KernelResults runKernels(bool wide, const Shape& s, std::uint64_t seed) {
  test::WideGuard guard(wide);
  Rng rng(seed);
  Dense<float> layer(s.in, s.out);
  layer.W = randomMat(s.out, s.in, rng);
  layer.b = randomMat(s.out, 1, rng);
  const MatF x = randomMat(s.in, s.batch, rng), dy = randomMat(s.out, s.batch, rng);
  const MatF below = randomMat(s.in, s.batch, rng).cwiseMax(0.0f);
  KernelResults r;
  r.y = MatF(s.out, s.batch);
  layer.forward(x, r.y, true);
  layer.dW = randomMat(s.out, s.in, rng);  // accumulated into
  layer.db = randomMat(s.out, 1, rng);
  layer.backward(x, dy, nullptr);
  r.dw = layer.dW;
  r.db = layer.db;
  r.dx = MatF(s.in, s.batch);
  layer.backwardInput(dy, r.dx);
  r.dx_masked = MatF(s.in, s.batch);
  const ConstMatRef<float> mask = below;
  layer.backwardInput(dy, r.dx_masked, &mask);
  Vec<float> value = randomMat(s.out * s.in, 1, rng), grad(s.out * s.in);
  Adam<float> opt({{value.data(), grad.data(), value.size()}}, AdamConfig{.lr = 1e-2});
  for (int t = 0; t < 3; ++t) {
    grad = randomMat(value.size(), 1, rng);
    opt.step();
  }
  r.x_adam = value;
  return r;
}

bool sameBits(const MatF& a, const MatF& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

// The 512-bit form of the AVX2 kernels must change nothing but the speed: a run is the same
// with or without it, bit for bit (simd_dispatch.h).
TEST(Kernels, WideRegistersGiveTheSameBitsAs256) {
  if (!simd::avx512Supported()) GTEST_SKIP() << "this CPU has no AVX-512";
  PathGuard guard(simd::Path::kAvx2);
  std::uint64_t seed = 100;
  for (const Shape& s : shapes()) {
    const KernelResults narrow = runKernels(false, s, ++seed), wide = runKernels(true, s, seed);
    const std::string where = describe(simd::Path::kAvx2, s);
    EXPECT_TRUE(sameBits(narrow.y, wide.y)) << "forward " << where;
    EXPECT_TRUE(sameBits(narrow.dw, wide.dw)) << "dW " << where;
    EXPECT_TRUE(sameBits(narrow.db, wide.db)) << "db " << where;
    EXPECT_TRUE(sameBits(narrow.dx, wide.dx)) << "dX " << where;
    EXPECT_TRUE(sameBits(narrow.dx_masked, wide.dx_masked)) << "masked dX " << where;
    EXPECT_TRUE(sameBits(narrow.x_adam, wide.x_adam)) << "Adam " << where;
  }
}

TEST(Kernels, SetWideNeedsAvx512AndReportsThePreviousWidth) {
  const bool start = simd::useWide();
  if (simd::avx512Supported()) {
    EXPECT_EQ(simd::setWide(!start), start);
    EXPECT_EQ(simd::useWide(), !start);
    simd::setWide(start);
  } else {
    EXPECT_FALSE(start);
    EXPECT_THROW(simd::setWide(true), std::invalid_argument);
  }
}

TEST(Kernels, SetActivePathSwitchesAndReportsThePreviousOne) {
  const simd::Path start = simd::activePath();
  EXPECT_EQ(simd::setActivePath(simd::Path::kGeneric), start);
  EXPECT_EQ(simd::activePath(), simd::Path::kGeneric);
  if (simd::avx2Supported()) {
    EXPECT_EQ(simd::setActivePath(simd::Path::kAvx2), simd::Path::kGeneric);
    EXPECT_TRUE(simd::useAvx2());
  } else {
    EXPECT_THROW(simd::setActivePath(simd::Path::kAvx2), std::invalid_argument);
  }
  simd::setActivePath(start);
}

}  // namespace
}  // namespace reach::nn
