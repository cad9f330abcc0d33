#include "reach/rl/curriculum.h"

#include <gtest/gtest.h>

namespace reach::rl {
namespace {

TEST(ConsecutiveSuccessScheduler, LowersAfterAStreakWithLargeThenSmallSteps) {
  ThresholdSteps steps;
  steps.floor = 0.08;
  ConsecutiveSuccessScheduler s(steps, 15);
  for (int i = 0; i < 14; ++i) EXPECT_FALSE(s.record(true));
  EXPECT_FALSE(s.record(false));  // a failure resets the streak
  for (int i = 0; i < 14; ++i) EXPECT_FALSE(s.record(true));
  EXPECT_NEAR(s.threshold(), 0.20, 1e-12);
  std::vector<double> seen;
  for (int round = 0; round < 12; ++round) {
    for (int i = 0; i < 15; ++i) s.record(true);
    seen.push_back(s.threshold());
  }
  const std::vector<double> expected = {0.18, 0.16, 0.14, 0.12, 0.10, 0.09,
                                        0.08, 0.08, 0.08, 0.08, 0.08, 0.08};
  ASSERT_EQ(seen.size(), expected.size());
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_NEAR(seen[i], expected[i], 1e-9) << i;
}

TEST(ConsecutiveSuccessScheduler, StateRoundTrips) {
  ConsecutiveSuccessScheduler a, b;
  for (int i = 0; i < 20; ++i) a.record(true);
  nn::BinaryWriter w;
  a.save(w);
  nn::BinaryReader r(w.bytes());
  b.load(r);
  EXPECT_EQ(a.threshold(), b.threshold());
  EXPECT_EQ(a.streak(), 5);
  EXPECT_EQ(b.streak(), 5);
}

TEST(EvaluationScheduler, AsksEveryKStepsAndLowersAtTheTargetRate) {
  EvaluationScheduler s({}, 1000, 100, 0.95);
  EXPECT_FALSE(s.evaluationDue(999));
  EXPECT_TRUE(s.evaluationDue(1000));
  EXPECT_FALSE(s.report(1000, 0.94));
  EXPECT_NEAR(s.threshold(), 0.20, 1e-12);
  EXPECT_FALSE(s.evaluationDue(1500));
  EXPECT_TRUE(s.evaluationDue(2000));
  EXPECT_TRUE(s.report(2000, 0.95));
  EXPECT_NEAR(s.threshold(), 0.18, 1e-12);
  nn::BinaryWriter w;
  s.save(w);
  EvaluationScheduler t({}, 1000, 100, 0.95);
  nn::BinaryReader r(w.bytes());
  t.load(r);
  EXPECT_FALSE(t.evaluationDue(2500));
  EXPECT_EQ(t.threshold(), s.threshold());
}

}  // namespace
}  // namespace reach::rl
