#pragma once
// The target seen by the camera instead of told by the simulator (the paper's image rows):
// wraps an environment whose episodes begin with a top-view frame, runs an extractor on each
// episode's first frame and writes its estimate where the agent reads the desired goal (the
// goal rows and the observation's target). Rewards and distances stay the environment's:
// the true distance is what is scored.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "reach/rl/env.h"
#include "reach/vision/extraction.h"

namespace reach::agent {

using FrameOf = std::function<const vision::Frame&(int env)>;

struct ImageTargetStats {
  int episodes = 0;
  std::array<int, vision::kExtractionStatuses> by_status{};  // vision::ExtractionStatus
  double extract_seconds = 0.0;
  // |estimate - true target| (m) of each counted episode, declined ones included, and
  // whether its frame was found.
  std::vector<double> errors;
  std::vector<std::uint8_t> found;
  int declined() const { return episodes - by_status[0]; }
};

class ImageTargetEnv final : public rl::VecEnvWrapper {
 public:
  // goal_offset: where the observation carries the desired goal. backgrounds, when set, gives
  // env i's episode's frame without the target, which the extractor is told before each
  // extraction (TargetExtractor::setEpisodeBackground: under an appearance the scene
  // changes per episode). A declined frame (the
  // target hidden) leaves the agent the extractor's best guess, or the table's centre.
  ImageTargetEnv(std::unique_ptr<rl::VecGoalEnv> inner, FrameOf frames,
                 std::unique_ptr<vision::TargetExtractor> extractor, int goal_offset,
                 Eigen::Vector3d fallback, FrameOf backgrounds = {});

  void reset(std::span<const std::uint8_t> mask,
             std::span<const std::optional<std::uint64_t>> seeds,
             rl::GoalObservationBatch& out) override;
  void step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) override;

  // Of env i's current episode: the simulator's target, the estimate and what the
  // extractor said.
  const Eigen::Vector3d& trueTarget(int i) const { return truth_.at(i); }
  const Eigen::Vector3d& estimate(int i) const { return estimate_.at(i); }
  vision::ExtractionStatus status(int i) const { return status_.at(i); }
  // Of the episodes reset with a seed (those the caller scores).
  const ImageTargetStats& stats() const { return stats_; }

 private:
  void overwrite(int i, rl::GoalObservationBatch& obs) const;
  void count(int i, const vision::Extraction& e, double seconds);

  FrameOf frames_;
  FrameOf backgrounds_;  // set: each episode's own frame without the target
  std::unique_ptr<vision::TargetExtractor> extractor_;
  int goal_offset_;
  Eigen::Vector3d fallback_;
  std::vector<Eigen::Vector3d> truth_, estimate_;
  std::vector<vision::ExtractionStatus> status_;
  ImageTargetStats stats_;
};

}  // namespace reach::agent
