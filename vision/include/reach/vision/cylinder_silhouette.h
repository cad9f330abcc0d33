#pragma once
// Where a cylinder appears in a pinhole image: the convex hull of the projections of its two
// end circles. A cylinder is the convex hull of its end discs and a perspective projection of
// a body in front of the camera keeps convex hulls, so this outline is exact up to the rim's
// sampling. It models how an upright cylinder seen off-centre shows its side (its outline's
// centre is not the image of its centre) and how a lying one looks.
#include <Eigen/Core>
#include <array>
#include <initializer_list>
#include <vector>

#include "reach/vision/frame.h"

namespace reach::vision {

struct CylinderPose {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit
};

// Upright at (x, y) on the table, or lying with its axis at yaw.
CylinderPose uprightAt(const CylinderGeometry& g, double x, double y);
CylinderPose lyingAt(const CylinderGeometry& g, double x, double y, double yaw);

// A convex polygon in pixel coordinates (u right, v down) with outward edge normals.
class ConvexPolygon {
 public:
  // Signed distance of p to the outline: negative inside, exact inside and near the edges
  // (outside, the distance to the nearest edge's line, which is all the fits need).
  double signedDistance(const Eigen::Vector2d& p) const {
    double d = -1e300;
    for (const auto& e : edges_) d = std::max(d, e.x() * p.x() + e.y() * p.y() - e.z());
    return d;
  }
  // Also the outward normal of the edge that decides it (the gradient of the distance).
  double signedDistance(const Eigen::Vector2d& p, Eigen::Vector2d* normal) const {
    double d = -1e300;
    normal->setZero();
    for (const auto& e : edges_) {
      const double de = e.x() * p.x() + e.y() * p.y() - e.z();
      if (de > d) {
        d = de;
        *normal = e.head<2>();
      }
    }
    return d;
  }
  double area() const;
  double perimeter() const;
  bool empty() const { return vertices_.empty(); }
  const std::vector<Eigen::Vector2d>& vertices() const { return vertices_; }
  // Bounding box: min (u, v) and max (u, v).
  Eigen::Vector2d lower() const { return lower_; }
  Eigen::Vector2d upper() const { return upper_; }
  // Whether p is within `pad` of the bounding box (farther pixels are saturated).
  bool nearBox(const Eigen::Vector2d& p, double pad) const {
    return p.x() > lower_.x() - pad && p.y() > lower_.y() - pad && p.x() < upper_.x() + pad &&
           p.y() < upper_.y() + pad;
  }
  // Per edge (nu, nv, c): n . p - c is p's distance to the edge's line, outward positive.
  const std::vector<Eigen::Vector3d>& edges() const { return edges_; }

  // The hull of points (Andrew's monotone chain); reuses this polygon's storage.
  void assignHull(std::vector<Eigen::Vector2d>& points);

 private:
  std::vector<Eigen::Vector2d> vertices_;  // counter-clockwise in (u, v)
  std::vector<Eigen::Vector3d> edges_;     // (nu, nv, c): n . p - c is the distance to the line
  Eigen::Vector2d lower_ = Eigen::Vector2d::Zero(), upper_ = Eigen::Vector2d::Zero();
};

// Builds outlines with preallocated scratch: no allocation once warm.
class SilhouetteProjector {
 public:
  explicit SilhouetteProjector(int rim_points = 32);
  // false when a rim point is behind the camera (no outline).
  bool project(const CameraView& view, const CylinderGeometry& g, const CylinderPose& pose,
               ConvexPolygon* out);
  // One end circle only: end = +0.5 the end the axis points to (an upright cylinder's cap),
  // -0.5 the other.
  bool projectEnd(const CameraView& view, const CylinderGeometry& g, const CylinderPose& pose,
                  double end, ConvexPolygon* out);

 private:
  bool projectEnds(const CameraView& view, const CylinderGeometry& g, const CylinderPose& pose,
                   std::initializer_list<double> ends, ConvexPolygon* out);
  int rim_points_;
  std::vector<Eigen::Vector2d> cos_sin_;
  std::vector<Eigen::Vector2d> points_;
};

}  // namespace reach::vision
