#include "reach/common/rng.h"

#include <gtest/gtest.h>

#include <cmath>

namespace reach {
namespace {

TEST(Rng, SameSeedSameStreamDifferentSeedDifferentStream) {
  Rng a(42), b(42), c(43);
  int differ = 0;
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next();
    EXPECT_EQ(x, b.next());
    differ += x != c.next();
  }
  EXPECT_GT(differ, 95);
}

TEST(Rng, UniformAndNormalHaveTheRightMoments) {
  Rng r(7);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform(-1.0, 3.0);
    ASSERT_GE(u, -1.0);
    ASSERT_LT(u, 3.0);
    su += u;
    const double g = r.normal();
    sn += g;
    sn2 += g * g;
  }
  EXPECT_NEAR(su / n, 1.0, 0.01);
  EXPECT_NEAR(sn / n, 0.0, 0.01);
  EXPECT_NEAR(sn2 / n, 1.0, 0.01);
}

TEST(Rng, StateRoundTripContinuesTheSameStream) {
  Rng r(1);
  r.normal();  // leaves a cached value in the state
  const auto saved = r.state();
  std::vector<double> first;
  for (int i = 0; i < 10; ++i) first.push_back(r.normal());
  Rng s(999);
  s.setState(saved);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(first[i], s.normal());
}

TEST(Rng, DerivedStreamsAreIndependentButReproducible) {
  EXPECT_EQ(Rng::derived(5, 1).next(), Rng::derived(5, 1).next());
  EXPECT_NE(Rng::derived(5, 1).next(), Rng::derived(5, 2).next());
  EXPECT_NE(Rng::derived(5, 1).next(), Rng(5).next());
}

TEST(Rng, BelowStaysInRange) {
  Rng r(3);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) ++counts[r.below(7)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
}

}  // namespace
}  // namespace reach
