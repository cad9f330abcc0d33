#pragma once
// `reach-agent train` without the command line: runs an experiment's stages on environments
// from an EnvProvider, writes metrics and checkpoints under the output directory and resumes
// from the last checkpoint. Training is cut into learn() calls that end at checkpoint
// boundaries, and a checkpoint holds everything the next call depends on (agent with replay
// buffer, curriculum, counters, rolling statistics), so a resumed run continues exactly as
// the uninterrupted run would have.
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "reach/agent/env_provider.h"
#include "reach/agent/experiment_config.h"
#include "reach/agent/run_lock.h"
#include "reach/agent/run_status.h"
#include "reach/rl/off_policy.h"

namespace reach::agent {

struct TrainOptions {
  std::string out_dir;
  bool resume = false;
  bool interactive_progress = false;
  std::FILE* progress_stream = stderr;  // nullptr: no progress output
  const std::atomic<bool>* interrupt = nullptr;
  // The caller's hold on out_dir, taken before anything slow (starting servers) so that a
  // second trainer is refused at once; without one, train() takes its own.
  const RunFolderLock* lock = nullptr;
  // Live progress for programs (RUN/status.json); the caller writes the final state.
  RunStatusFile* status = nullptr;
  // A second learner thread (rl::OffPolicyAgent::setSecondThread); the run is the same
  // either way.
  bool second_thread = false;
};

struct TrainOutcome {
  bool completed = false;  // false: interrupted (a checkpoint was written)
  std::int64_t episodes = 0;
  std::int64_t env_steps = 0, updates = 0;
  double wall_time_s = 0.0;     // over all runs of this experiment (resumes add up)
  double session_time_s = 0.0;  // this call only
  double final_threshold = 0.0;
  std::string checkpoint_dir, metrics_csv;
  std::string agent_space;  // the final agent's action space
  std::unique_ptr<rl::OffPolicyAgent> agent;
};

// config_yaml: the experiment's YAML (with overrides applied), stored with each checkpoint.
TrainOutcome train(const ExperimentConfig& config, const std::string& config_yaml,
                   EnvProvider& envs, const TrainOptions& options);

// The action space the agent of stage s acts in: the last space of the chain of stages that
// continue from s.
std::string agentSpaceForStage(const ExperimentConfig& config, int stage);

// Checkpoint paths under an output directory.
std::string checkpointDirOf(const std::string& out_dir);
std::string metricsCsvOf(const std::string& out_dir);

}  // namespace reach::agent
