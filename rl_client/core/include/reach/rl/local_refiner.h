#pragma once
// Local-model refinement of deterministic actions (locally weighted regression in the manner of
// Atkeson and Schaal's robot learning): around the policy's action, the replay's nearest
// actions and the achieved goals they led to give an affine model achieved ~ c + J (a - a0),
// and a damped least-squares step moves the action so that the model reaches the desired goal.
// A sparse-reward critic says nothing inside its threshold, so a policy trained on it misses by
// millimetres it never had a reason to remove; the replay already holds the outcomes that would
// remove them. Only the agent's own experience is used; nothing is simulated.
//
// Valid where the outcome of an action depends on the action alone, as in one-step episodes
// from a fixed reset pose (the reaching task's): neighbours are chosen in action space. The
// replay must hold no transitions of an earlier curriculum stage with fewer joints (their
// unmoved joints ignored the action); the app's config check enforces both.
// Used twice (OffPolicyAgent): on the deterministic actions of the final evaluation, and,
// optionally, on a share of the exploration actions (plus a little noise), so that the replay
// gathers outcomes near the solutions, where the models are fitted.
// Measured on the default experiment (seeds 1/2/3, avg d): trained without refined
// exploration 0.0119/0.0136/0.0146 m for the policy alone, 0.0073/0.0091/0.0091 m refined;
// with it 0.0105/0.0103/0.0097 m for the policy alone, 0.0053/0.0058/0.0048 m refined. The
// precision left is the affine model's curvature error over neighbourhoods ~0.15 action units wide
// (the replay's density in six dimensions); a local quadratic model (28 terms, 128 neighbours)
// gained only ~5 % (0.0071/0.0085/0.0087 m) and is not worth its cost.
// The precision that was left was mostly the table's: a command into it stops where the arm
// meets it, an outcome that jumps by up to 5 mm for 2e-4 of action. With models of free
// transitions only (RefineConfig::contact_free) and anchored at the nearest sample
// (RefineConfig::anchor), the default reaches 0.0018/0.0016/0.0016 m, 0.98 at 1 cm.
// With restart (RefineConfig::restart), the replay's best outcome for the goal is refined too:
// it took the paper table's rows with every seed at the paper from 11 to 14 of 17
// (docs/reproduction.md), by fixing targets that a policy on the wrong branch missed by 20 cm.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "reach/rl/nn_types.h"
#include "reach/rl/replay_buffer.h"

namespace reach::rl {

struct RefineConfig {
  int iterations = 0;   // Gauss-Newton steps per action; 0: off
  int neighbours = 64;  // replay transitions per local model
  // Tikhonov weight on the model's slope (a poorly spread neighbourhood keeps a small slope
  // instead of an arbitrary one), in goal units^2 per action unit^2.
  double ridge = 1e-4;
  // Damped least squares (goal units^2): directions the model resolves worse than
  // sqrt(damping) per action unit barely move the action. Measured on the default experiment
  // (seed 1, avg d): 1e-4 0.0170 m (worse than unrefined: steps along ill-resolved
  // directions), 3e-3 0.0086, 1e-2 0.0074, 1e-1 0.0079.
  double damping = 1e-2;
  // A step is at most this multiple of the farthest neighbour's distance: the affine model
  // holds only where its data is.
  double trust = 0.3;
  // The first step's scan of the whole replay keeps this many x neighbours as a pool; later
  // steps pick from the pool while that provably gives the same neighbours as a full scan
  // (and scan again when not). 0: scan the whole replay at every step.
  int candidates = 4;
  // Refined exploration (training): this share of the exploration actions is the refined
  // deterministic action plus Gaussian noise of std explore_noise (action units), so that the
  // replay gathers outcomes near the solutions, where the local models need them; 0: off.
  double explore_fraction = 0.0;
  double explore_noise = 0.01;
  // Start from the replay's best outcome when it beats the policy's: a policy can settle on
  // the wrong inverse-kinematics branch for a few goals (a base joint held at its limit while
  // the goal lies past it) and miss them by decimetres, where no local step helps. The replayed
  // action whose achieved goal lies nearest the desired one is refined too when that outcome
  // is nearer than the model predicts for the policy's action, and the better of the two
  // refined actions is kept.
  bool restart = false;
  // Contact-free models: only transitions whose joints reached their commanded positions
  // serve as neighbours and restarts. A command into the table stops where the arm meets it,
  // a stop that moves by up to 5 mm for 2e-4 of action (the contact's solver), so no model
  // of such outcomes resolves millimetres; free outcomes are the arm's smooth kinematics.
  // Needs `joints`. A command the simulator clamps at a joint limit counts as not reached
  // too. The refined action itself may still meet the table.
  bool contact_free = false;
  // The model through the nearest neighbour's outcome: offset = y_nearest + J (a - a_nearest).
  // The weighted fit's own offset carries the curvature of the whole neighbourhood (its
  // radius squared); the anchored one only that over the distance to the nearest sample,
  // which refined exploration keeps small near the solutions.
  bool anchor = false;
  // Largest |reached - commanded| (action units, any joint) that still counts as free.
  double free_tolerance = 0.01;
  // Where each action dimension's joint position lies in the observation: that dimension's
  // reached action value is (next_obs(row) - offset) / scale.
  struct ReachedJoint {
    int row = 0;
    double offset = 0, scale = 1;
  };
  std::vector<ReachedJoint> joints;
  bool enabled() const { return iterations > 0; }
};

class LocalRefiner {
 public:
  LocalRefiner(int action_dim, int goal_dim, RefineConfig config);

  // Refines one normalised action (action_dim x 1, in [-1, 1]) toward desired (goal_dim x 1),
  // from the replay's transitions. A step is kept only if the model fitted where it lands
  // predicts a smaller miss than the one it started from. Leaves the action unchanged while
  // the replay holds fewer than 4 x neighbours transitions.
  void refine(const ReplayBuffer& replay, const ConstMatRef<Real>& desired, MatRef<Real> action);
  // Whether refine() changes anything with this replay (enabled, and enough transitions).
  bool active(const ReplayBuffer& replay) const {
    return config_.enabled() && replay.validCount() >= 4 * config_.neighbours;
  }
  // Scans of the whole replay so far (one per refinement when the pool serves every step).
  std::int64_t fullScans() const { return full_scans_; }

 private:
  // Fills nearest_ (slots) and nearest_d2_ with the config's neighbours nearest to a, exactly
  // as a scan of the whole replay would; returns the squared distance of the farthest. first:
  // a new refinement, whose pool is stale.
  double findNeighbours(const ReplayBuffer& replay, const Eigen::VectorXd& a, bool first);
  // Brings usable_ up to date with the replay.
  void updateUsable(const ReplayBuffer& replay);
  // Whether slot i may serve as a neighbour or restart: valid, and free when contact_free.
  bool usable(const ReplayBuffer& replay, int i) const;
  int poolSize() const {
    return std::max(config_.neighbours, config_.candidates * config_.neighbours);
  }
  // The pool: the poolSize() valid slots nearest to a, from a scan of them all.
  void scanAll(const ReplayBuffer& replay, const Eigen::VectorXd& a);
  // The neighbours nearest to a within the pool; the squared distance of the farthest.
  double selectFromPool(const ReplayBuffer& replay, const Eigen::VectorXd& a);
  // The affine model's offset c (goal) and Jacobian J (goal x action) around a.
  void fitModel(const ReplayBuffer& replay, const Eigen::VectorXd& a, double radius2);
  // Gauss-Newton steps from a_ toward g_; leaves the best action in best_a_ and returns the
  // miss the model predicts for it (start_miss: the one it predicts for a_ itself).
  double descend(const ReplayBuffer& replay, double* start_miss = nullptr);
  // The valid slot whose achieved goal lies nearest g; its distance in dist_out.
  int nearestOutcome(const ReplayBuffer& replay, const Eigen::VectorXd& g, double* dist_out) const;
  // The damped least-squares step toward g on the current model, at most `limit` long.
  void solveStep(const Eigen::VectorXd& g, double limit);

  int action_dim_;
  RefineConfig config_;
  Eigen::VectorXd dist2_;  // squared distances of every slot from the pool's centre
  std::vector<int> nearest_, pool_;
  std::vector<double> nearest_d2_;
  std::vector<std::pair<double, int>> heap_;  // (squared distance, slot) while selecting
  // Per slot (contact_free): valid, and its joints reached the command; free_count_ of them.
  std::vector<std::uint8_t> free_;
  std::int64_t free_episodes_ = -1;  // replay.episodesAdded() when free_ was filled
  int free_count_ = 0;
  Eigen::VectorXd pool_centre_;
  double pool_radius_ = 0;  // distance of the pool's farthest slot from its centre
  std::int64_t full_scans_ = 0;
  Eigen::MatrixXd design_, targets_, normal_, rhs_, beta_, jacobian_, jjt_;
  Eigen::VectorXd offset_, weights_, a_, best_a_, refined_, g_, miss_, delta_, coeff_;
  Eigen::LDLT<Eigen::MatrixXd> normal_ldlt_, jjt_ldlt_;  // preallocated factorisations
};

}  // namespace reach::rl
