// The set of outline shifts that labelled pixels allow, against brute force: an outline (the
// 24-gon of a rendered cylinder's cap) whose pixels are labelled from a known shift, some of
// them unknown as under the arm.
#include "reach/vision/feasible_region.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace reach::vision {
namespace {

constexpr double kRadius = 3.3;  // pixels, about the cap of the upright cylinder

ConvexPolygon capOutline(const Eigen::Vector2d& centre) {
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 24; ++i) {
    const double a = 2 * std::numbers::pi * i / 24;
    points.push_back(centre + kRadius * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  ConvexPolygon p;
  p.assignHull(points);
  return p;
}

// Pixel centres near the outline labelled by the outline moved by `truth` (the farther ones
// cannot bound a shift of a pixel or two); those `known` keeps.
template <class Known>
std::vector<KnownPixel> labels(const ConvexPolygon& outline, const Eigen::Vector2d& truth,
                               Known known) {
  std::vector<KnownPixel> out;
  for (int r = 0; r < 40; ++r) {
    for (int c = 0; c < 40; ++c) {
      const Eigen::Vector2d uv(c + 0.5, r + 0.5);
      if (std::abs(outline.signedDistance(uv)) > 3 || !known(uv)) continue;
      out.push_back({uv, outline.signedDistance(uv - truth) < 0 ? 1.0 : 0.0});
    }
  }
  return out;
}

struct BruteForce {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  double reach = 0;  // from the centroid
};

// Every shift on a fine grid that each label agrees with.
BruteForce bruteForce(const ConvexPolygon& outline, const std::vector<KnownPixel>& known) {
  constexpr double kStep = 0.01;
  std::vector<Eigen::Vector2d> feasible;
  for (double u = -1.5; u <= 1.5; u += kStep) {
    for (double v = -1.5; v <= 1.5; v += kStep) {
      const Eigen::Vector2d t(u, v);
      bool ok = true;
      for (const KnownPixel& k : known) {
        if ((outline.signedDistance(k.uv - t) < 0) != (k.inside > 0.5)) {
          ok = false;
          break;
        }
      }
      if (ok) feasible.push_back(t);
    }
  }
  BruteForce b;
  if (feasible.empty()) return b;
  for (const auto& t : feasible) b.centroid += t;
  b.centroid /= static_cast<double>(feasible.size());
  for (const auto& t : feasible) b.reach = std::max(b.reach, (t - b.centroid).norm());
  return b;
}

TEST(FeasibleRegion, FullyLabelledOutlineIsFixedToATenthOfAPixel) {
  const ConvexPolygon outline = capOutline({20.0, 20.0});
  const Eigen::Vector2d truth(0.23, -0.17);
  const auto known = labels(outline, truth, [](const Eigen::Vector2d&) { return true; });
  FeasibleRegion region;
  const Eigen::Vector2d estimate =
      region.centre({{&outline, &known}}, Eigen::Vector2d::Zero(), true);
  const double reach = region.reach(Eigen::Matrix2d::Identity());  // in pixels
  EXPECT_LE((estimate - truth).norm(), reach);
  EXPECT_LT(reach, 0.2);
}

// The arm hides all but an arc of the outline: the set is long and curved, where one tangent
// per pixel misjudges it. Found exactly, its centroid and reach are the brute force's.
TEST(FeasibleRegion, PartlyHiddenOutlineMatchesBruteForce) {
  const ConvexPolygon outline = capOutline({20.0, 20.0});
  for (const Eigen::Vector2d& truth : {Eigen::Vector2d(0.23, -0.17), Eigen::Vector2d(-0.4, 0.31)}) {
    // Known: the upper left quarter of the outline's surroundings and a few pixels of its
    // top right; the rest unknown.
    const auto known = labels(outline, truth, [](const Eigen::Vector2d& uv) {
      return (uv.x() < 20 && uv.y() < 20) || (uv.x() < 22 && uv.y() < 17);
    });
    const BruteForce brute = bruteForce(outline, known);
    ASSERT_GT(brute.reach, 0.3) << "the labels should leave the shift open";
    FeasibleRegion region;
    const Eigen::Vector2d estimate =
        region.centre({{&outline, &known}}, Eigen::Vector2d::Zero(), true);
    const double reach = region.reach(Eigen::Matrix2d::Identity());
    EXPECT_LT((estimate - brute.centroid).norm(), 0.02) << truth.transpose();
    EXPECT_NEAR(reach, brute.reach, 0.03) << truth.transpose();
    EXPECT_LE((estimate - truth).norm(), reach) << truth.transpose();
  }
}

TEST(FeasibleRegion, ContradictingLabelsLeaveNoSet) {
  const ConvexPolygon outline = capOutline({20.0, 20.0});
  auto known =
      labels(outline, Eigen::Vector2d::Zero(), [](const Eigen::Vector2d&) { return true; });
  for (KnownPixel& k : known) {
    if ((k.uv - Eigen::Vector2d(20.5, 20.5)).norm() < 0.1) k.inside = 0.0;  // a hole in the middle
  }
  FeasibleRegion region;
  region.centre({{&outline, &known}}, Eigen::Vector2d::Zero(), true);
  EXPECT_TRUE(region.region().empty());
  EXPECT_TRUE(std::isinf(region.reach(Eigen::Matrix2d::Identity())));
}

}  // namespace
}  // namespace reach::vision
