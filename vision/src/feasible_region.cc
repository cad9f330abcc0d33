#include "reach/vision/feasible_region.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace reach::vision {
namespace {

constexpr double kSearch = 1.5;  // pixels: the set is sought within this of the start
// The box's half-diagonal: how far a shift in it moves a pixel across an edge's line.
constexpr double kReach = kSearch * std::numbers::sqrt2;
// The outline model is not pixel-exact (a rasteriser's tie rules): where no shift satisfies
// every pixel, each may be off by a little.
constexpr double kSlack = 0.15;  // pixels
// A linearised set reaching farther than this from its centroid (about 1.5 mm on the table)
// is found exactly.
constexpr double kExactFrom = 0.2;  // pixels
// The exact set's convex pieces followed at most (up to 37 on the test sets).
constexpr std::size_t kMaxPieces = 512;

// Clips a convex polygon (in place) to the half-plane g . p + c >= 0. Inlined: a frame clips
// a few hundred times, and a call each would cost the pipeline about 5 % of its time.
[[gnu::always_inline]] inline void clipHalfPlane(std::vector<Eigen::Vector2d>& poly,
                                                 std::vector<Eigen::Vector2d>& tmp,
                                                 const Eigen::Vector2d& g, double c) {
  tmp.clear();
  for (std::size_t i = 0, n = poly.size(); i < n; ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % n];
    const double fa = g.dot(a) + c, fb = g.dot(b) + c;
    if (fa >= 0) tmp.push_back(a);
    if ((fa >= 0) != (fb >= 0)) tmp.push_back(a + (fa / (fa - fb)) * (b - a));
  }
  poly.swap(tmp);
}

Eigen::Vector2d polygonCentroid(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t i = 0, n = p.size(); i < n; ++i) {
    const Eigen::Vector2d& u = p[i];
    const Eigen::Vector2d& v = p[(i + 1) % n];
    const double w = u.x() * v.y() - v.x() * u.y();
    a += w;
    c += w * (u + v);
  }
  if (std::abs(a) < 1e-12) {
    c.setZero();
    for (const auto& q : p) c += q;
    return c / static_cast<double>(p.size());
  }
  return c / (3.0 * a);
}

// An axis-aligned box around shifts, for the bounds of an edge's d - n . t over it.
struct Box {
  Eigen::Vector2d centre, half;
  template <class Edge>
  double most(const Edge& e) const {
    return e.d - e.n.dot(centre) + e.n.cwiseAbs().dot(half);
  }
  template <class Edge>
  double least(const Edge& e) const {
    return e.d - e.n.dot(centre) - e.n.cwiseAbs().dot(half);
  }
};

Box boxOf(const std::vector<Eigen::Vector2d>& poly) {
  Eigen::Vector2d lo = poly.front(), hi = poly.front();
  for (const auto& v : poly) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {0.5 * (lo + hi), 0.5 * (hi - lo)};
}

double polygonArea(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (std::size_t i = 0, n = p.size(); i < n; ++i) {
    const Eigen::Vector2d& u = p[i];
    const Eigen::Vector2d& v = p[(i + 1) % n];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * std::abs(a);
}

double largestNorm(const std::vector<Eigen::Vector2d>& points) {
  double r = 0;
  for (const auto& v : points) r = std::max(r, v.norm());
  return r;
}

void searchBox(std::vector<Eigen::Vector2d>& box) {
  box = {{-kSearch, -kSearch}, {kSearch, -kSearch}, {kSearch, kSearch}, {-kSearch, kSearch}};
}

}  // namespace

Eigen::Vector2d FeasibleRegion::centre(std::initializer_list<Constraint> constraints,
                                       Eigen::Vector2d shift, bool exact) {
  gather(constraints, shift);
  shift = linearCentre(shift);
  if (!exact || (!region_.empty() && largestNorm(region_) <= kExactFrom)) return shift;
  gather(constraints, shift);
  return exactCentre(shift);
}

double FeasibleRegion::reach(const Eigen::Matrix2d& jacobian) const {
  if (region_.empty()) return std::numeric_limits<double>::infinity();  // pixels contradict
  const Eigen::PartialPivLU<Eigen::Matrix2d> lu(jacobian);
  double r = 0;
  for (const auto& v : region_) r = std::max(r, lu.solve(v).norm());
  return r;
}

// Pixels that can bound the set: within the search box's reach of an outline.
void FeasibleRegion::gather(std::initializer_list<Constraint> constraints,
                            const Eigen::Vector2d& shift) {
  candidates_.clear();
  for (const Constraint& con : constraints) {
    for (const KnownPixel& k : *con.pixels) {
      if (!con.outline->nearBox(k.uv - shift, 1.5 + kSearch)) continue;
      const double sign = k.inside > 0.5 ? -1.0 : 1.0;
      if (sign * con.outline->signedDistance(k.uv - shift) > 1.5 + kSearch) continue;
      candidates_.push_back({con.outline, k.uv, sign});
    }
  }
}

// Each pixel's condition linearised at the current shift (its deciding edge's tangent),
// refreshed twice.
Eigen::Vector2d FeasibleRegion::linearCentre(Eigen::Vector2d shift) {
  for (int pass = 0; pass < 2; ++pass) {
    planes_.clear();
    for (const auto& k : candidates_) {
      Eigen::Vector2d n = Eigen::Vector2d::Zero();
      const double margin = k.sign * k.outline->signedDistance(k.uv - shift, &n);
      if (margin <= 1.5) planes_.push_back({-k.sign * n, margin});
    }
    if (!clipLinear(0.0) && !clipLinear(kSlack)) {
      region_.clear();
      return shift;
    }
    const Eigen::Vector2d c = polygonCentroid(region_);
    shift += c;
    for (auto& v : region_) v -= c;
    if (c.norm() < 1e-4) break;
  }
  return shift;
}

// Clips the search box by every plane, each loosened by slack; false when nothing is left.
bool FeasibleRegion::clipLinear(double slack) {
  searchBox(region_);
  for (const auto& p : planes_) {
    clipHalfPlane(region_, tmp_, p.n, p.d + slack);
    if (region_.size() < 3) return false;
  }
  return true;
}

Eigen::Vector2d FeasibleRegion::exactCentre(const Eigen::Vector2d& shift) {
  collectConditions(shift);
  if (!exactRegion(0.0) && !exactRegion(kSlack)) {
    region_.clear();
    return shift;
  }
  return shift + centroid_;
}

// Every candidate's edges that can decide its condition for a shift t in the search box:
// d - n . t moves by at most kReach.
void FeasibleRegion::collectConditions(const Eigen::Vector2d& shift) {
  conditions_.clear();
  edges_.clear();
  for (const auto& k : candidates_) {
    const Eigen::Vector2d q = k.uv - shift;
    const bool inside = k.sign < 0;
    Condition con{inside, static_cast<int>(edges_.size()), 0};
    bool always = false;  // an outside pixel no shift in the box brings inside
    for (const Eigen::Vector3d& e : k.outline->edges()) {
      const double d = e.x() * q.x() + e.y() * q.y() - e.z();
      if (!inside && d - kReach >= 0) always = true;
      if (d + kReach + kSlack > 0) edges_.push_back({e.head<2>(), d});
    }
    con.count = static_cast<int>(edges_.size()) - con.first;
    if (always || (inside && con.count == 0)) {
      edges_.resize(con.first);
      continue;
    }
    conditions_.push_back(con);
  }
}

// The pixels inside bound a convex polygon exactly (each edge of each is a half-plane); each
// pixel outside then takes away the convex polygon of shifts that bring it inside. false
// when nothing is left.
bool FeasibleRegion::exactRegion(double slack) {
  searchBox(polygon_);
  Box box = boxOf(polygon_);
  for (const Condition& con : conditions_) {
    if (!con.inside) continue;
    for (int i = con.first; i < con.first + con.count; ++i) {
      const Edge& e = edges_[i];
      if (box.most(e) <= slack) continue;  // inside for every shift left
      clipHalfPlane(polygon_, tmp_, e.n, slack - e.d);
      if (polygon_.size() < 3) return false;
      box = boxOf(polygon_);
    }
  }
  pieces_.assign(1, {0, static_cast<int>(polygon_.size())});
  points_ = polygon_;
  for (const Condition& con : conditions_) {
    if (con.inside) continue;
    const auto out = [&](int i) { return box.least(edges_[i]) >= -slack; };
    bool always = false;  // kept out of every shift left by one edge
    for (int i = con.first; i < con.first + con.count && !always; ++i) always = out(i);
    if (!always && !cutOut(con, slack)) return false;
  }
  settle();
  return true;
}

// The pieces less the shifts where every edge of con lets its pixel in: of each piece, the
// part outside edge k's line but inside the lines of the edges before it, for each k (parts
// that do not overlap). false when no piece is left; true and unchanged when the pieces
// hold too many parts to follow (the set is then a little larger than it is).
bool FeasibleRegion::cutOut(const Condition& con, double slack) {
  next_pieces_.clear();
  next_points_.clear();
  for (const auto& [first, count] : pieces_) {
    const auto begin = points_.begin() + first, end = begin + count;
    if (keptOut(con, begin, end, slack)) {  // the usual case: one edge keeps it out of all
      next_pieces_.push_back({static_cast<int>(next_points_.size()), count});
      next_points_.insert(next_points_.end(), begin, end);
      continue;
    }
    for (int k = 0; k < con.count; ++k) {
      part_.assign(begin, end);
      for (int i = 0; i < k && part_.size() >= 3; ++i) {
        const Edge& e = edges_[con.first + i];
        clipHalfPlane(part_, tmp_, e.n, -e.d - slack);  // lets it in: d - n . t < -slack
      }
      const Edge& e = edges_[con.first + k];
      if (part_.size() >= 3) clipHalfPlane(part_, tmp_, -e.n, e.d + slack);  // keeps it out
      if (part_.size() < 3 || polygonArea(part_) < 1e-10) continue;
      next_pieces_.push_back(
          {static_cast<int>(next_points_.size()), static_cast<int>(part_.size())});
      next_points_.insert(next_points_.end(), part_.begin(), part_.end());
    }
  }
  if (next_pieces_.empty()) return false;
  if (next_pieces_.size() > kMaxPieces) return true;
  pieces_.swap(next_pieces_);
  points_.swap(next_points_);
  return true;
}

bool FeasibleRegion::keptOut(const Condition& con,
                             std::vector<Eigen::Vector2d>::const_iterator begin,
                             std::vector<Eigen::Vector2d>::const_iterator end, double slack) const {
  for (int i = con.first; i < con.first + con.count; ++i) {
    const Edge& e = edges_[i];
    if (std::all_of(begin, end,
                    [&](const Eigen::Vector2d& t) { return e.d - e.n.dot(t) >= -slack; }))
      return true;
  }
  return false;
}

// The set's centroid (its pieces' centroids weighted by area), and region_: every corner of
// the pieces relative to it.
void FeasibleRegion::settle() {
  double area = 0;
  centroid_.setZero();
  for (const auto& [first, count] : pieces_) {
    part_.assign(points_.begin() + first, points_.begin() + first + count);
    const double a = polygonArea(part_);
    centroid_ += a * polygonCentroid(part_);
    area += a;
  }
  if (area > 1e-12) {
    centroid_ /= area;
  } else {  // a sliver: the mean of its corners
    centroid_ = polygonCentroid(points_);
  }
  region_.assign(points_.begin(), points_.end());
  for (auto& v : region_) v -= centroid_;
}

}  // namespace reach::vision
