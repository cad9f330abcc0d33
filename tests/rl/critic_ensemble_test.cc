// The critic ensemble shared by TD3/DDPG and SAC: target minimum, TD regression, the actor's
// action gradients, Polyak targets and checkpoints, checked against independent copies of
// its critics.
#include "reach/rl/critic_ensemble.h"

#include <gtest/gtest.h>

namespace reach::rl {
namespace {

constexpr int kState = 5, kAction = 2, kBatch = 16;

MatR randomMat(int rows, int cols, Rng& rng) {
  MatR m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<Real>(rng.normal());
  return m;
}

CriticEnsemble makeEnsemble(int count, std::uint64_t seed) {
  CriticEnsemble e(count, kState, kAction, {16, 16}, kBatch, 1e-2);
  Rng rng(seed);
  e.init(rng);
  return e;
}

// Q(s, a) of a copy of net, so the ensemble's own buffers are not touched.
MatR evaluate(const nn::Mlp<Real>& net, const MatR& s, const MatR& a) {
  nn::Mlp<Real> q = net;
  const int b = static_cast<int>(s.cols());
  q.input(b).topRows(kState) = s;
  q.input(b).bottomRows(kAction) = a;
  q.forward(b);
  return q.output(b);
}

MatR minOfCritics(const CriticEnsemble& e, const MatR& s, const MatR& a) {
  MatR q = evaluate(e.critic(0), s, a);
  for (int i = 1; i < e.size(); ++i) q = q.cwiseMin(evaluate(e.critic(i), s, a));
  return q;
}

MatR minTarget(CriticEnsemble& e, const MatR& s, const MatR& a) {
  e.targetAction(static_cast<int>(s.cols())) = a;
  return e.minTarget(s);
}

struct Data {
  MatR s, a;
  VecR y;
};

Data randomData(std::uint64_t seed) {
  Rng rng(seed);
  Data d{randomMat(kState, kBatch, rng), randomMat(kAction, kBatch, rng), {}};
  d.y = randomMat(kBatch, 1, rng);
  return d;
}

TEST(CriticEnsemble, TargetsStartAsCopiesAndFollowOnlyThroughPolyak) {
  CriticEnsemble e = makeEnsemble(2, 1);
  const Data d = randomData(2);
  const MatR initial = minTarget(e, d.s, d.a);
  EXPECT_EQ(initial, minOfCritics(e, d.s, d.a));
  // The two critics are drawn independently, so the minimum is not always the first.
  EXPECT_NE(initial, evaluate(e.critic(0), d.s, d.a));

  for (int i = 0; i < 20; ++i) e.fit(d.s, d.a, d.y, kBatch);
  EXPECT_NE(minOfCritics(e, d.s, d.a), initial);
  EXPECT_EQ(minTarget(e, d.s, d.a), initial);
  e.polyak(0);
  EXPECT_EQ(minTarget(e, d.s, d.a), initial);
  e.polyak(1);
  EXPECT_EQ(minTarget(e, d.s, d.a), minOfCritics(e, d.s, d.a));
}

TEST(CriticEnsemble, FitRegressesEveryCriticOntoTheTargets) {
  CriticEnsemble e = makeEnsemble(2, 3);
  const Data d = randomData(4);
  auto mse = [&](int i) {
    return (evaluate(e.critic(i), d.s, d.a).transpose() - d.y).squaredNorm() / kBatch;
  };
  const double before[2] = {mse(0), mse(1)};
  for (int i = 0; i < 300; ++i) e.fit(d.s, d.a, d.y, kBatch);
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(before[i], 0.1);
    EXPECT_LT(mse(i), 0.05 * before[i]) << "critic " << i;
  }
}

// d(-mean_j Q(s_j, a_j)) / da of a copy of net, every sample.
MatR actionGrad(const nn::Mlp<Real>& net, const MatR& s, const MatR& a) {
  nn::Mlp<Real> q = net;
  const int b = static_cast<int>(s.cols());
  q.input(b).topRows(kState) = s;
  q.input(b).bottomRows(kAction) = a;
  q.forward(b);
  q.gradOutput(b).setConstant(Real(-1) / static_cast<Real>(b));
  q.backward(b, false, true);
  return q.inputGrad(b).bottomRows(kAction);
}

TEST(CriticEnsemble, MinActionGradTakesEachSampleFromItsSmallerCritic) {
  CriticEnsemble e = makeEnsemble(2, 5);
  const Data d = randomData(6);
  const MatR q0 = evaluate(e.critic(0), d.s, d.a), q1 = evaluate(e.critic(1), d.s, d.a);
  const MatR g0 = actionGrad(e.critic(0), d.s, d.a), g1 = actionGrad(e.critic(1), d.s, d.a);
  const MatR grad = e.minActionGrad(d.s, d.a);
  ASSERT_EQ(grad.rows(), kAction);
  ASSERT_EQ(grad.cols(), kBatch);
  int from_first = 0;
  for (int j = 0; j < kBatch; ++j) {
    const bool first = q0(0, j) <= q1(0, j);
    from_first += first;
    const MatR expected = first ? g0.col(j) : g1.col(j);
    for (int i = 0; i < kAction; ++i) EXPECT_FLOAT_EQ(grad(i, j), expected(i)) << i << "," << j;
  }
  EXPECT_GT(from_first, 0);
  EXPECT_LT(from_first, kBatch);
  EXPECT_GT(g0.norm(), 1e-4);
}

TEST(CriticEnsemble, FirstActionGradIsTheFirstCriticsAndLeavesItsWeightsAlone) {
  CriticEnsemble e = makeEnsemble(2, 7);
  const Data d = randomData(8);
  const MatR expected = actionGrad(e.critic(0), d.s, d.a);
  const MatR grad = e.firstActionGrad(d.s, d.a);
  for (Eigen::Index i = 0; i < grad.size(); ++i)
    EXPECT_FLOAT_EQ(grad.data()[i], expected.data()[i]);
  // A later fit must not see gradient left over from the actor path: compare with a twin.
  CriticEnsemble twin = makeEnsemble(2, 7);
  e.fit(d.s, d.a, d.y, kBatch);
  twin.fit(d.s, d.a, d.y, kBatch);
  EXPECT_EQ(evaluate(e.critic(0), d.s, d.a), evaluate(twin.critic(0), d.s, d.a));

  // With a single critic (DDPG) the minimum is that critic.
  CriticEnsemble single = makeEnsemble(1, 9);
  const MatR first = single.firstActionGrad(d.s, d.a);
  EXPECT_EQ(MatR(single.minActionGrad(d.s, d.a)), first);
  EXPECT_EQ(minTarget(single, d.s, d.a), evaluate(single.critic(0), d.s, d.a));
}

TEST(CriticEnsemble, CheckpointRestoresCriticsTargetsAndOptimiserState) {
  CriticEnsemble a = makeEnsemble(2, 11);
  const Data d = randomData(12);
  for (int i = 0; i < 5; ++i) a.fit(d.s, d.a, d.y, kBatch);
  a.polyak(0.5);
  nn::BinaryWriter w;
  a.save(w);

  CriticEnsemble b = makeEnsemble(2, 99);
  nn::BinaryReader r(w.bytes());
  b.load(r);
  EXPECT_TRUE(r.atEnd());
  EXPECT_EQ(minTarget(b, d.s, d.a), minTarget(a, d.s, d.a));
  // Equal only if the Adam moments and step counts came back too.
  a.fit(d.s, d.a, d.y, kBatch);
  b.fit(d.s, d.a, d.y, kBatch);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(evaluate(a.critic(i), d.s, d.a), evaluate(b.critic(i), d.s, d.a));
  }
}

}  // namespace
}  // namespace reach::rl
