#include "reach/vision/cylinder_silhouette.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace reach::vision {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

CylinderPose uprightAt(const CylinderGeometry& g, double x, double y) {
  return {{x, y, g.uprightCentreZ()}, Eigen::Vector3d::UnitZ()};
}

CylinderPose lyingAt(const CylinderGeometry& g, double x, double y, double yaw) {
  return {{x, y, g.lyingCentreZ()}, {std::cos(yaw), std::sin(yaw), 0.0}};
}

double ConvexPolygon::area() const {
  double a = 0;
  for (std::size_t i = 0, n = vertices_.size(); i < n; ++i) {
    const auto& p = vertices_[i];
    const auto& q = vertices_[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * std::abs(a);
}

double ConvexPolygon::perimeter() const {
  double l = 0;
  for (std::size_t i = 0, n = vertices_.size(); i < n; ++i) {
    l += (vertices_[(i + 1) % n] - vertices_[i]).norm();
  }
  return l;
}

void ConvexPolygon::assignHull(std::vector<Eigen::Vector2d>& pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  const std::size_t n = pts.size();
  vertices_.resize(2 * n);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {  // lower hull
    while (k >= 2 && cross(vertices_[k - 2], vertices_[k - 1], pts[i]) <= 0) --k;
    vertices_[k++] = pts[i];
  }
  for (std::size_t i = n - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross(vertices_[k - 2], vertices_[k - 1], pts[i]) <= 0) --k;
    vertices_[k++] = pts[i];
  }
  vertices_.resize(k > 1 ? k - 1 : k);
  edges_.resize(vertices_.size());
  lower_ = upper_ = vertices_.empty() ? Eigen::Vector2d::Zero() : vertices_.front();
  for (std::size_t i = 0, m = vertices_.size(); i < m; ++i) {
    const Eigen::Vector2d& p = vertices_[i];
    const Eigen::Vector2d d = vertices_[(i + 1) % m] - p;
    // Counter-clockwise (positive cross products): the interior is on the left of each edge.
    const Eigen::Vector2d normal = Eigen::Vector2d(d.y(), -d.x()).normalized();
    edges_[i] = {normal.x(), normal.y(), normal.dot(p)};
    lower_ = lower_.cwiseMin(p);
    upper_ = upper_.cwiseMax(p);
  }
}

SilhouetteProjector::SilhouetteProjector(int rim_points)
    : rim_points_(rim_points), cos_sin_(rim_points), points_(2 * rim_points) {
  for (int i = 0; i < rim_points; ++i) {
    const double a = 2.0 * std::numbers::pi * i / rim_points;
    cos_sin_[i] = {std::cos(a), std::sin(a)};
  }
}

bool SilhouetteProjector::project(const CameraView& view, const CylinderGeometry& g,
                                  const CylinderPose& pose, ConvexPolygon* out) {
  return projectEnds(view, g, pose, {-0.5, 0.5}, out);
}

bool SilhouetteProjector::projectEnd(const CameraView& view, const CylinderGeometry& g,
                                     const CylinderPose& pose, double end, ConvexPolygon* out) {
  return projectEnds(view, g, pose, {end}, out);
}

bool SilhouetteProjector::projectEnds(const CameraView& view, const CylinderGeometry& g,
                                      const CylinderPose& pose, std::initializer_list<double> ends,
                                      ConvexPolygon* out) {
  const Eigen::Vector3d a = pose.axis.normalized();
  // Any two unit vectors orthogonal to the axis span the end circles.
  const Eigen::Vector3d helper =
      std::abs(a.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d b1 = a.cross(helper).normalized();
  const Eigen::Vector3d b2 = a.cross(b1);
  const Eigen::Isometry3d cam_from_world = view.world_from_camera.inverse();
  const Intrinsics& k = view.intrinsics;
  points_.resize(ends.size() * static_cast<std::size_t>(rim_points_));
  std::size_t n = 0;
  for (double side : ends) {
    const Eigen::Vector3d end = pose.centre + side * g.length * a;
    for (int i = 0; i < rim_points_; ++i) {
      const Eigen::Vector3d w = end + g.radius * (cos_sin_[i].x() * b1 + cos_sin_[i].y() * b2);
      const Eigen::Vector3d c = cam_from_world * w;
      if (c.z() <= 1e-9) return false;
      points_[n++] = {k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy};
    }
  }
  out->assignHull(points_);
  return out->vertices().size() >= 3;
}

}  // namespace reach::vision
