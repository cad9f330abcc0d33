#include <gtest/gtest.h>

#include "reach/common/rng.h"
#include "reach/rl/normalizer.h"
#include "reach/rl/reward.h"

namespace reach::rl {
namespace {

// Goals at distances 0.03, 0.08, 0.15 and 0.5 from the origin.
struct Goals {
  MatR achieved{MatR::Zero(3, 4)}, desired{MatR::Zero(3, 4)};
  Goals() {
    achieved(0, 0) = 0.03f;
    achieved(1, 1) = 0.08f;
    achieved(2, 2) = 0.15f;
    achieved(0, 3) = 0.3f;
    achieved(1, 3) = 0.4f;
  }
};

TEST(Reward, SparseDenseAndExtraDenseFollowTheFacts) {
  Goals g;
  VecR r(4), s(4);
  RewardFunction f{RewardType::kSparse, 0.1};
  f.compute(g.achieved, g.desired, r.data(), s.data());
  EXPECT_EQ(r, (VecR(4) << 1, 1, 0, 0).finished());
  EXPECT_EQ(s, (VecR(4) << 1, 1, 0, 0).finished());
  f.type = RewardType::kDense;
  f.compute(g.achieved, g.desired, r.data());
  EXPECT_FLOAT_EQ(r(0), 1);
  EXPECT_FLOAT_EQ(r(1), 1);
  EXPECT_FLOAT_EQ(r(2), -0.15f);
  EXPECT_FLOAT_EQ(r(3), -0.5f);
  f.type = RewardType::kExtraDense;
  f.compute(g.achieved, g.desired, r.data());
  EXPECT_FLOAT_EQ(r(0), 3);  // below tau / 2
  EXPECT_FLOAT_EQ(r(1), 1);
  EXPECT_FLOAT_EQ(r(2), -0.15f);
  // The scalar form agrees with the batch form.
  EXPECT_FLOAT_EQ(static_cast<float>(f(0.5)), r(3));
  EXPECT_EQ(parseRewardType("extra_dense"), RewardType::kExtraDense);
  EXPECT_EQ(parseRewardType("bogus"), std::nullopt);
}

TEST(Normalizer, MatchesBatchStatisticsAcrossIncrementalUpdates) {
  Rng rng(11);
  MatR data(2, 1000);
  for (int j = 0; j < 1000; ++j) {
    data(0, j) = static_cast<float>(rng.normal(3.0, 2.0));
    data(1, j) = static_cast<float>(rng.normal(-1.0, 0.5));
  }
  Normalizer n(2, 5.0);
  for (int s = 0; s < 1000; s += 100) n.update(data.middleCols(s, 100));
  const Mat<double> d = data.cast<double>();
  const Vec<double> mean = d.rowwise().mean();
  const Vec<double> sd = ((d.colwise() - mean).rowwise().squaredNorm() / 1000.0).cwiseSqrt();
  EXPECT_LT((n.mean() - mean).norm(), 1e-9);
  EXPECT_LT((n.stddev() - sd).norm(), 1e-9);
  MatR out(2, 1000);
  n.normalize(data, out);
  EXPECT_NEAR(out.row(0).mean(), 0.0, 1e-4);
  EXPECT_NEAR(std::sqrt(out.row(1).squaredNorm() / 1000.0), 1.0, 1e-3);
}

TEST(Normalizer, ClipsAndRoundTrips) {
  Normalizer n(1, 2.0);
  MatR x(1, 4);
  x << 0, 1, 0, 1;  // mean 0.5, std 0.5
  n.update(x);
  MatR far(1, 2), out(1, 2);
  far << 100, -100;
  n.normalize(far, out);
  EXPECT_FLOAT_EQ(out(0, 0), 2.0f);
  EXPECT_FLOAT_EQ(out(0, 1), -2.0f);
  nn::BinaryWriter w;
  n.save(w);
  Normalizer m(1);
  nn::BinaryReader r(w.bytes());
  m.load(r);
  MatR probe(1, 1), a(1, 1), b(1, 1);
  probe << 0.8f;
  n.normalize(probe, a);
  m.normalize(probe, b);
  EXPECT_EQ(a, b);
  EXPECT_FLOAT_EQ(a(0, 0), 0.6f);
}

}  // namespace
}  // namespace reach::rl
