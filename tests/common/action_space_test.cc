#include "reach/common/action_space.h"

#include <gtest/gtest.h>

#include <numbers>

namespace reach {
namespace {

TEST(ActionSpace, NamedSpacesMatchTheFacts) {
  const auto a1 = findActionSpace("a1");
  ASSERT_TRUE(a1);
  EXPECT_EQ(a1->activeJoints(), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(findActionSpace("A2")->activeJoints(), (std::vector<int>{0, 1, 2, 4}));
  EXPECT_EQ(findActionSpace("A3")->activeDims(), 6);
  EXPECT_FALSE(findActionSpace("A4"));
  EXPECT_DOUBLE_EQ(findActionSpace("A3")->low[5], -std::numbers::pi);
}

TEST(ActionSpace, NormalisedMapsOntoBoundsAndBack) {
  const auto a2 = *findActionSpace("A2");
  std::vector<double> a = {-1.0, 1.0, 0.0, 0.5};
  std::vector<double> q(6);
  a2.toJointTargets(a, q);
  EXPECT_DOUBLE_EQ(q[0], -std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(q[1], 0.0);
  EXPECT_DOUBLE_EQ(q[2], 3 * std::numbers::pi / 8);
  EXPECT_DOUBLE_EQ(q[3], 0.0);  // held fixed
  EXPECT_DOUBLE_EQ(q[4], 0.75 * std::numbers::pi / 2);
  std::vector<double> back(4);
  a2.toNormalised(q, back);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(back[i], a[i], 1e-12);
}

TEST(ActionSpace, OutOfRangeActionsAreClampedAndWrongSizesRejected) {
  const auto a1 = *findActionSpace("A1");
  std::vector<double> q(6);
  a1.toJointTargets(std::vector<double>{5.0, -5.0, 2.0}, q);
  EXPECT_DOUBLE_EQ(q[0], std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(q[1], -std::numbers::pi / 2);
  EXPECT_THROW(a1.toJointTargets(std::vector<double>{0.0, 0.0}, q), std::invalid_argument);
  EXPECT_THROW(a1.toJointTargets(std::vector<double>(4, 0.0), q), std::invalid_argument);
}

}  // namespace
}  // namespace reach
