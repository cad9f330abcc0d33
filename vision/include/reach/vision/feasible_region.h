#pragma once
// The image shifts of an outline that every labelled pixel near it agrees with (each label
// says on which side of the outline the pixel centre lies): with the labels exact, the true
// shift lies in that set, and its centroid is the estimate of least expected squared error.
// The classical pipeline's last step (classical_extractor.h). No frame allocates once warm.
#include <Eigen/Core>
#include <initializer_list>
#include <utility>
#include <vector>

#include "reach/vision/cylinder_silhouette.h"

namespace reach::vision {

// A pixel whose content the fit knows: inside the target (1) or plain background (0).
// Pixels the arm changed, and pixels outside the image, are unknown and not listed.
struct KnownPixel {
  Eigen::Vector2d uv;
  double inside = 0.0;
};

// Pixels whose label (inside or outside) constrains where an outline may lie.
struct Constraint {
  const ConvexPolygon* outline;
  const std::vector<KnownPixel>* pixels;
};

class FeasibleRegion {
 public:
  // The centroid of the set, as a shift of the outlines (placed at `shift`). Each pixel's
  // condition is first linearised at the current shift (refreshed twice): enough where the
  // set is small, as it is when most of the outline is seen. Where it reaches farther (the arm
  // hides much of the outline) and `exact`, the set is found exactly, as the linearised one
  // is neither inside nor around it (an edge's tangent overstates what a pixel inside allows
  // and understates what a pixel outside allows): a polygon from the pixels inside (every
  // edge), less the polygons of shifts that would bring a pixel outside in. Returns the
  // shift unchanged where the conditions contradict each other even with a little slack
  // (region() is then empty); otherwise region() spans the set, relative to the returned
  // shift.
  Eigen::Vector2d centre(std::initializer_list<Constraint> constraints, Eigen::Vector2d shift,
                         bool exact);
  // How far (metres) the positions in the set reach from the returned shift; infinite where
  // the pixels contradict each other. jacobian: d(u, v) / d(x, y) at the estimate.
  double reach(const Eigen::Matrix2d& jacobian) const;
  // The corners of the set's polygon (linearised) or of its convex pieces (exact).
  const std::vector<Eigen::Vector2d>& region() const { return region_; }

 private:
  // A pixel's condition on the shift t (relative to the shift the set is sought around): the
  // pixel is inside the outline when every edge's d - n . t <= slack, outside when one
  // edge's d - n . t >= -slack. Only the edges that can decide within the search box.
  struct Condition {
    bool inside;
    int first, count;  // into edges_
  };
  struct Edge {
    Eigen::Vector2d n;
    double d;
  };
  struct Candidate {
    const ConvexPolygon* outline;
    Eigen::Vector2d uv;
    double sign;  // -1: the label says inside, +1: outside
  };
  void gather(std::initializer_list<Constraint> constraints, const Eigen::Vector2d& shift);
  Eigen::Vector2d linearCentre(Eigen::Vector2d shift);
  bool clipLinear(double slack);
  Eigen::Vector2d exactCentre(const Eigen::Vector2d& shift);
  void collectConditions(const Eigen::Vector2d& shift);
  bool exactRegion(double slack);
  bool cutOut(const Condition& con, double slack);
  // Whether one edge of con keeps its pixel out for every corner of a piece.
  bool keptOut(const Condition& con, std::vector<Eigen::Vector2d>::const_iterator begin,
               std::vector<Eigen::Vector2d>::const_iterator end, double slack) const;
  void settle();

  std::vector<Candidate> candidates_;
  std::vector<Edge> planes_;  // the linearised conditions: n . t + d >= 0
  std::vector<Condition> conditions_;
  std::vector<Edge> edges_;
  std::vector<Eigen::Vector2d> region_, polygon_, tmp_, part_;
  // The exact set: convex pieces that do not overlap, each (first, count) into points_.
  std::vector<std::pair<int, int>> pieces_, next_pieces_;
  std::vector<Eigen::Vector2d> points_, next_points_;
  Eigen::Vector2d centroid_ = Eigen::Vector2d::Zero();
};

}  // namespace reach::vision
