#include <gtest/gtest.h>

#include <filesystem>

#include "reach/nn/adam.h"
#include "reach/nn/mlp.h"
#include "temp_path.h"

namespace reach::nn {
namespace {

using test::tempPath;

// f(x) = 0.5 * sum a_i (x_i - t_i)^2, ill-conditioned on purpose.
struct Quadratic {
  Vec<double> a{Vec<double>::LinSpaced(4, 0.1, 10.0)};
  Vec<double> t{Vec<double>::LinSpaced(4, -1.0, 2.0)};
  void grad(const Vec<double>& x, Vec<double>& g) const { g = a.cwiseProduct(x - t); }
};

TEST(Adam, MinimisesAQuadratic) {
  Quadratic q;
  Vec<double> x = Vec<double>::Zero(4), g = Vec<double>::Zero(4);
  Adam<double> opt({{x.data(), g.data(), 4}}, {.lr = 0.05});
  for (int i = 0; i < 2000; ++i) {
    q.grad(x, g);
    opt.step();
  }
  EXPECT_LT((x - q.t).norm(), 1e-3);
  EXPECT_EQ(opt.steps(), 2000);
}

TEST(Adam, FirstStepMovesEachParameterByTheLearningRate) {
  // Bias correction makes the first update lr * sign(g) whatever the gradient's scale.
  Vec<double> x = Vec<double>::Zero(3), g(3);
  g << 1e-3, -5.0, 100.0;
  Adam<double> opt({{x.data(), g.data(), 3}}, {.lr = 0.01});
  opt.step();
  EXPECT_NEAR(x(0), -0.01, 1e-7);
  EXPECT_NEAR(x(1), 0.01, 1e-7);
  EXPECT_NEAR(x(2), -0.01, 1e-7);
}

TEST(Adam, SavedStateContinuesIdentically) {
  Quadratic q;
  Vec<double> x1 = Vec<double>::Zero(4), g1(4), x2, g2(4);
  Adam<double> a1({{x1.data(), g1.data(), 4}}, {.lr = 0.05});
  for (int i = 0; i < 10; ++i) {
    q.grad(x1, g1);
    a1.step();
  }
  BinaryWriter w;
  a1.save(w);
  x2 = x1;
  Adam<double> a2({{x2.data(), g2.data(), 4}}, {.lr = 0.05});
  BinaryReader r(w.bytes());
  a2.load(r);
  for (int i = 0; i < 10; ++i) {
    q.grad(x1, g1);
    a1.step();
    q.grad(x2, g2);
    a2.step();
  }
  EXPECT_EQ(x1, x2);
}

TEST(MlpIo, SaveLoadRoundTripGivesIdenticalOutputs) {
  Rng rng(7);
  Mlp<float> a({4, 16, 16, 2}, Activation::kRelu, Activation::kTanh, 5);
  Mlp<float> b({4, 16, 16, 2}, Activation::kRelu, Activation::kTanh, 5);
  a.init(rng);
  b.init(rng);
  const std::string path = tempPath("mlp.bin");
  BinaryWriter w;
  a.save(w);
  saveBytes(path, w.bytes());
  BinaryReader r(loadBytes(path));
  b.load(r);
  EXPECT_TRUE(r.atEnd());
  Mat<float> x = Mat<float>::Random(4, 5);
  a.forward(x);
  b.forward(x);
  EXPECT_EQ(Mat<float>(a.output(5)), Mat<float>(b.output(5)));
  std::filesystem::remove(path);
}

TEST(MlpIo, ShapeMismatchAndTruncationAreRejected) {
  Rng rng(8);
  Mlp<float> a({4, 16, 2}, Activation::kRelu, Activation::kIdentity, 1);
  Mlp<float> wider({4, 32, 2}, Activation::kRelu, Activation::kIdentity, 1);
  Mlp<float> deeper({4, 16, 16, 2}, Activation::kRelu, Activation::kIdentity, 1);
  a.init(rng);
  BinaryWriter w;
  a.save(w);
  BinaryReader r1(w.bytes());
  EXPECT_THROW(wider.load(r1), std::runtime_error);
  BinaryReader r2(w.bytes());
  EXPECT_THROW(deeper.load(r2), std::runtime_error);
  BinaryReader r3(w.bytes().substr(0, w.bytes().size() - 3));
  Mlp<float> same({4, 16, 2}, Activation::kRelu, Activation::kIdentity, 1);
  EXPECT_THROW(same.load(r3), std::runtime_error);
}

TEST(Mlp, PolyakAndCopyMoveTargetsTowardSource) {
  Rng rng(9);
  Mlp<double> src({2, 3, 1}, Activation::kRelu, Activation::kIdentity, 1), dst = src;
  src.init(rng);
  dst.init(rng);
  const Mat<double> before = dst.layer(0).W;
  dst.polyakFrom(src, 0.25);
  EXPECT_LT((dst.layer(0).W - (0.25 * src.layer(0).W + 0.75 * before)).norm(), 1e-12);
  dst.copyParamsFrom(src);
  EXPECT_EQ(dst.layer(1).W, src.layer(1).W);
}

TEST(Mlp, BatchLargerThanBuffersThrows) {
  Mlp<float> net({2, 3, 1}, Activation::kRelu, Activation::kIdentity, 4);
  EXPECT_THROW(net.forward(5), std::out_of_range);
}

}  // namespace
}  // namespace reach::nn
