#include "reach/rl/local_refiner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace reach::rl {

LocalRefiner::LocalRefiner(int action_dim, int goal_dim, RefineConfig config)
    : action_dim_(action_dim), config_(config) {
  if (config_.iterations < 0) throw std::invalid_argument("refine: iterations must be >= 0");
  if (!(config_.explore_fraction >= 0 && config_.explore_fraction <= 1) ||
      !(config_.explore_noise >= 0)) {
    throw std::invalid_argument("refine: explore_fraction must be in [0, 1], explore_noise >= 0");
  }
  if (config_.explore_fraction > 0 && !config_.enabled()) {
    throw std::invalid_argument("refine: explore_fraction needs iterations > 0");
  }
  if (!config_.enabled()) return;
  if (config_.neighbours < action_dim + 2) {
    throw std::invalid_argument("refine: neighbours must exceed the action dimension + 1");
  }
  if (!(config_.ridge >= 0) || !(config_.damping > 0) || !(config_.trust > 0)) {
    throw std::invalid_argument("refine: ridge must be >= 0, damping and trust > 0");
  }
  const int k = config_.neighbours, p = action_dim + 1;
  if (config_.candidates < 0) throw std::invalid_argument("refine: candidates must be >= 0");
  if (config_.contact_free && static_cast<int>(config_.joints.size()) != action_dim) {
    throw std::invalid_argument("refine: contact_free needs one joint per action dimension");
  }
  for (const auto& j : config_.joints) {
    if (j.row < 0 || !(j.scale > 0)) {
      throw std::invalid_argument("refine: joints need a row >= 0 and a scale > 0");
    }
  }
  if (!(config_.free_tolerance > 0)) throw std::invalid_argument("refine: free_tolerance > 0");
  nearest_.resize(k);
  nearest_d2_.resize(k);
  heap_.reserve(poolSize());
  pool_.reserve(poolSize());
  design_.resize(k, p);
  targets_.resize(k, goal_dim);
  weights_.resize(k);
  normal_.resize(p, p);
  rhs_.resize(p, goal_dim);
  beta_.resize(p, goal_dim);
  jacobian_.resize(goal_dim, action_dim);
  jjt_.resize(goal_dim, goal_dim);
  offset_.resize(goal_dim);
  g_.resize(goal_dim);
  miss_.resize(goal_dim);
  a_.resize(action_dim);
  best_a_.resize(action_dim);
  refined_.resize(action_dim);
  delta_.resize(action_dim);
  coeff_.resize(goal_dim);
  // Sized by factorising an identity of each size: LDLT(size) leaves its status unset, and
  // moving such an LDLT reads it (UBSan: an invalid ComputationInfo).
  normal_ldlt_.compute(Eigen::MatrixXd::Identity(p, p));
  jjt_ldlt_.compute(Eigen::MatrixXd::Identity(goal_dim, goal_dim));
}

namespace {

// Keeps the k smallest (squared distance, slot) pairs offered: a max-heap of the best so far.
// Once full, the caller skips every slot not below its top (almost all of them) without a
// call; a selection over all n indices cost most of a refinement.
class NearestK {
 public:
  NearestK(std::vector<std::pair<double, int>>& heap, int k) : heap_(heap), k_(k) { heap_.clear(); }
  bool beats(double d2) const { return d2 < top_; }
  void add(double d2, int slot) {
    if (static_cast<int>(heap_.size()) < k_) {
      heap_.emplace_back(d2, slot);
      std::push_heap(heap_.begin(), heap_.end());
    } else {
      std::pop_heap(heap_.begin(), heap_.end());
      heap_.back() = {d2, slot};
      std::push_heap(heap_.begin(), heap_.end());
    }
    if (static_cast<int>(heap_.size()) == k_) top_ = heap_.front().first;
  }

 private:
  std::vector<std::pair<double, int>>& heap_;
  int k_;
  double top_ = std::numeric_limits<double>::infinity();
};

}  // namespace

void LocalRefiner::updateUsable(const ReplayBuffer& replay) {
  if (!config_.contact_free || free_episodes_ == replay.episodesAdded()) return;
  const int n = replay.size();
  free_.assign(n, 1);
  if (replay.validCount() < n) {
    for (int i = 0; i < n; ++i) free_[i] = replay.episodeLength(i) > 0;
  }
  for (int r = 0; r < action_dim_; ++r) {
    const auto& j = config_.joints[r];
    if (j.row >= replay.next_obs.rows()) {
      throw std::invalid_argument("refine: a joint's row lies past the observation");
    }
    const Real offset = static_cast<Real>(j.offset), scale = static_cast<Real>(j.scale);
    const Real tolerance = static_cast<Real>(config_.free_tolerance);
    for (int i = 0; i < n; ++i) {
      const Real reached = (replay.next_obs(j.row, i) - offset) / scale;
      if (std::abs(reached - std::clamp(replay.action(r, i), Real(-1), Real(1))) > tolerance) {
        free_[i] = 0;
      }
    }
  }
  free_count_ = static_cast<int>(std::count(free_.begin(), free_.end(), 1));
  free_episodes_ = replay.episodesAdded();
}

bool LocalRefiner::usable(const ReplayBuffer& replay, int i) const {
  if (config_.contact_free) return free_[i];  // valid and free
  return replay.validCount() == replay.size() || replay.episodeLength(i) > 0;
}

void LocalRefiner::scanAll(const ReplayBuffer& replay, const Eigen::VectorXd& a) {
  const int n = replay.size();
  if (dist2_.size() < n) dist2_.resize(replay.capacity());
  // Row by row: contiguous in the output, and no per-column reduction over a dynamic size.
  dist2_.head(n).setZero();
  for (int r = 0; r < action_dim_; ++r) {
    dist2_.head(n).array() +=
        (replay.action.row(r).head(n).transpose().cast<double>().array() - a[r]).square();
  }
  NearestK nearest(heap_, poolSize());
  for (int i = 0; i < n; ++i) {
    const double d2 = dist2_[i];
    if (nearest.beats(d2) && usable(replay, i)) nearest.add(d2, i);
  }
  pool_.resize(heap_.size());
  for (std::size_t c = 0; c < heap_.size(); ++c) pool_[c] = heap_[c].second;
  pool_centre_ = a;
  pool_radius_ = std::sqrt(heap_.front().first);
  ++full_scans_;
}

double LocalRefiner::selectFromPool(const ReplayBuffer& replay, const Eigen::VectorXd& a) {
  const int k = config_.neighbours;
  NearestK nearest(heap_, k);
  for (int slot : pool_) {
    const double d2 = (replay.action.col(slot).cast<double>() - a).squaredNorm();
    if (nearest.beats(d2)) nearest.add(d2, slot);
  }
  for (int r = 0; r < k; ++r) {
    nearest_[r] = heap_[r].second;
    nearest_d2_[r] = heap_[r].first;
  }
  return heap_.front().first;
}

double LocalRefiner::findNeighbours(const ReplayBuffer& replay, const Eigen::VectorXd& a,
                                    bool first) {
  if (!first && config_.candidates > 0) {
    const double radius2 = selectFromPool(replay, a);
    // Exact: a slot outside the pool lies at least pool_radius_ from the pool's centre, so
    // at least pool_radius_ - |a - centre| from a: no nearer than the k-th found.
    if (std::sqrt(radius2) + (a - pool_centre_).norm() <= pool_radius_) return radius2;
  }
  scanAll(replay, a);
  return selectFromPool(replay, a);
}

void LocalRefiner::fitModel(const ReplayBuffer& replay, const Eigen::VectorXd& a, double radius2) {
  for (int r = 0; r < config_.neighbours; ++r) {
    const int i = nearest_[r];
    // Tricube weights in distance: the nearest neighbours shape the local slope most.
    const double u = std::sqrt(std::min(nearest_d2_[r] / (radius2 * 1.0001), 1.0));
    weights_[r] = std::pow(1.0 - u * u * u, 3) + 1e-6;
    design_(r, 0) = 1.0;
    design_.row(r).tail(action_dim_) = (replay.action.col(i).cast<double>() - a).transpose();
    targets_.row(r) = replay.next_achieved.col(i).cast<double>().transpose();
  }
  normal_.noalias() = design_.transpose() * weights_.asDiagonal() * design_;
  normal_.diagonal().tail(action_dim_).array() += config_.ridge;
  rhs_.noalias() = design_.transpose() * weights_.asDiagonal() * targets_;
  normal_ldlt_.compute(normal_);
  beta_ = normal_ldlt_.solve(rhs_);
  offset_ = beta_.row(0).transpose();
  jacobian_ = beta_.bottomRows(action_dim_).transpose();
  if (config_.anchor) {
    const int nearest =
        nearest_[std::min_element(nearest_d2_.begin(), nearest_d2_.end()) - nearest_d2_.begin()];
    offset_.noalias() = jacobian_ * (a - replay.action.col(nearest).cast<double>());
    offset_ += replay.next_achieved.col(nearest).cast<double>();
  }
}

void LocalRefiner::solveStep(const Eigen::VectorXd& g, double limit) {
  // Minimum-norm damped least squares: delta = J^T (J J^T + lambda I)^-1 (g - c).
  jjt_.noalias() = jacobian_ * jacobian_.transpose();
  jjt_.diagonal().array() += config_.damping;
  miss_ = g - offset_;
  jjt_ldlt_.compute(jjt_);
  coeff_ = jjt_ldlt_.solve(miss_);
  delta_.noalias() = jacobian_.transpose() * coeff_;
  const double norm = delta_.norm();
  if (norm > limit) delta_ *= limit / norm;
}

int LocalRefiner::nearestOutcome(const ReplayBuffer& replay, const Eigen::VectorXd& g,
                                 double* dist_out) const {
  const int n = replay.size();
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double d2 = (replay.next_achieved.col(i).cast<double>() - g).squaredNorm();
    if (d2 < best_d2 && usable(replay, i)) {
      best_d2 = d2;
      best = i;
    }
  }
  *dist_out = std::sqrt(best_d2);
  return best;
}

double LocalRefiner::descend(const ReplayBuffer& replay, double* start_miss) {
  double best_miss = std::numeric_limits<double>::infinity();
  // One fit more than steps: the last one only judges the last step.
  for (int it = 0; it <= config_.iterations; ++it) {
    const double radius2 = findNeighbours(replay, a_, it == 0);
    fitModel(replay, a_, radius2);
    const double miss = (g_ - offset_).norm();
    if (it == 0 && start_miss) *start_miss = miss;
    if (!(miss < best_miss)) break;
    best_miss = miss;
    best_a_ = a_;
    if (it == config_.iterations) break;
    solveStep(g_, config_.trust * std::sqrt(radius2));
    a_ = (a_ + delta_).cwiseMax(-1.0).cwiseMin(1.0);
  }
  return best_miss;
}

void LocalRefiner::refine(const ReplayBuffer& replay, const ConstMatRef<Real>& desired,
                          MatRef<Real> action) {
  if (!active(replay)) return;
  updateUsable(replay);
  if (config_.contact_free && free_count_ < 4 * config_.neighbours) return;
  a_ = action.col(0).cast<double>();
  g_ = desired.col(0).cast<double>();
  double policy_miss = 0;
  const double refined_miss = descend(replay, &policy_miss);
  if (config_.restart) {
    double replayed_miss = 0;
    const int slot = nearestOutcome(replay, g_, &replayed_miss);
    if (slot >= 0 && replayed_miss < policy_miss) {
      refined_ = best_a_;
      a_ = replay.action.col(slot).cast<double>();
      if (!(descend(replay) < refined_miss)) best_a_ = refined_;
    }
  }
  action.col(0) = best_a_.cast<Real>();
}

}  // namespace reach::rl
