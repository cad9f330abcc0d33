#pragma once
// The TrainingCallback of reach-agent: counts episodes, moves the threshold as the curriculum
// decides (applied to agent and env together), writes metrics rows, drives the progress
// display and stops learn() at checkpoint boundaries or on an interrupt.
#include <atomic>
#include <cstdint>
#include <functional>

#include "reach/agent/curriculum_state.h"
#include "reach/agent/progress.h"
#include "reach/agent/run_status.h"
#include "reach/agent/training_metrics.h"
#include "reach/rl/off_policy.h"

namespace reach::agent {

struct TrainCounters {
  int stage = 0;
  std::int64_t stage_episodes = 0;  // finished in the current stage
  std::int64_t episodes = 0;        // finished over all stages
};

// Sets the threshold of agent and env (and eval env, if any) to `threshold`.
void applyThreshold(rl::OffPolicyAgent& agent, rl::VecGoalEnv& env, rl::VecGoalEnv* eval_env,
                    double threshold);

class CurriculumCallback final : public rl::TrainingCallback {
 public:
  CurriculumCallback(Curriculum& curriculum, rl::VecGoalEnv& env, rl::VecGoalEnv* eval_env,
                     TrainCounters& counters, RollingStats& rolling);

  void stopAtStageEpisodes(std::int64_t n) { stop_at_ = n; }
  void setInterrupt(const std::atomic<bool>* flag) { interrupt_ = flag; }
  void setMetrics(MetricsCsv* csv, std::int64_t every, std::function<double()> wall_time);
  // Either may be null: the progress line for people, status.json for programs.
  void setProgress(ProgressDisplay* progress, RunStatusFile* status, std::int64_t total_episodes,
                   int stages);
  // Learning rates fall linearly from 1 to final_fraction times the configured ones over
  // the stage's episodes.
  void setLearningRateSchedule(double final_fraction, std::int64_t stage_episodes);

  void onEpisodeEnd(rl::OffPolicyAgent& agent, const rl::EpisodeSummary& episode) override;
  bool onStep(rl::OffPolicyAgent& agent) override;

  int thresholdChanges() const { return changes_; }
  bool interrupted() const { return interrupt_ && interrupt_->load(); }
  ProgressInfo progressInfo() const;

 private:
  Curriculum& curriculum_;
  rl::VecGoalEnv& env_;
  rl::VecGoalEnv* eval_env_;
  TrainCounters& counters_;
  RollingStats& rolling_;
  std::int64_t stop_at_ = INT64_MAX;
  const std::atomic<bool>* interrupt_ = nullptr;
  MetricsCsv* csv_ = nullptr;
  std::int64_t metrics_every_ = 100;
  std::function<double()> wall_time_;
  ProgressDisplay* progress_ = nullptr;
  RunStatusFile* status_ = nullptr;
  std::int64_t total_episodes_ = 0;
  int stages_ = 1;
  int changes_ = 0;
  double lr_final_fraction_ = 1.0;
  std::int64_t lr_stage_episodes_ = 0;
};

}  // namespace reach::agent
