#pragma once
// The facts' settle rule: every tracked point moved less than `tolerance` over the last
// `window` steps. Positions at the window's start are kept; the window restarts whenever
// a point leaves its ball, and a full window without that means settled.
#include <Eigen/Core>
#include <span>
#include <vector>

namespace reach::sim {

class StabilityMonitor {
 public:
  void configure(std::size_t points, double tolerance, int window_steps) {
    anchor_.resize(points);
    tolerance_sq_ = tolerance * tolerance;
    window_steps_ = window_steps;
  }
  void start(std::span<const Eigen::Vector3d> positions) {
    std::copy(positions.begin(), positions.end(), anchor_.begin());
    steps_in_window_ = 0;
  }
  // Call once per physics step with the new positions; true once settled.
  bool update(std::span<const Eigen::Vector3d> positions) {
    ++steps_in_window_;
    for (std::size_t i = 0; i < anchor_.size(); ++i) {
      if ((positions[i] - anchor_[i]).squaredNorm() >= tolerance_sq_) {
        start(positions);
        return false;
      }
    }
    return steps_in_window_ >= window_steps_;
  }

 private:
  std::vector<Eigen::Vector3d> anchor_;
  double tolerance_sq_ = 0.0;
  int window_steps_ = 1;
  int steps_in_window_ = 0;
};

}  // namespace reach::sim
