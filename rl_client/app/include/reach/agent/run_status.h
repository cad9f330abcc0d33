#pragma once
// RUN/status.json: the trainer's state and live progress for programs (reach-web), as
// ProgressDisplay is for people. Written atomically (rename; no fsync: it is rewritten every
// fraction of a second and a stale copy after a power loss is harmless), at most
// kStatusInterval apart, so that a reader sees each report shortly after the trainer makes it.
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>

#include "reach/agent/progress.h"

namespace reach::agent {

inline constexpr std::chrono::milliseconds kStatusInterval{100};

struct RunStatus {
  // running, finished (trained and evaluated or --skip-eval), interrupted (stopped with a
  // checkpoint), failed (error says why).
  std::string state = "running";
  pid_t pid = 0;
  std::string experiment;
  std::string algorithm;  // SAC, TD3, DDPG
  ProgressInfo progress;
  double episodes_per_s = 0.0;  // over the last few seconds
  double wall_time_s = 0.0;     // this run's training time so far (resumes add up)
  std::string error;
};

std::string runStatusPathOf(const std::string& out_dir);

class RunStatusFile {
 public:
  // Writes the "running" state at once.
  explicit RunStatusFile(const std::string& out_dir);
  void setExperiment(std::string name, std::string algorithm);
  // Cheap when called every step: writes at most every kStatusInterval (force: now).
  void update(const ProgressInfo& info, double wall_time_s, bool force = false);
  // The final state (finished, interrupted or failed), written at once. Never throws (it runs
  // in error handlers): a failure to write is printed on stderr.
  void finish(const std::string& state, const std::string& error = {}) noexcept;

 private:
  void write();
  std::string path_;
  RunStatus status_;
  std::chrono::steady_clock::time_point last_write_{}, rate_since_{};
  std::int64_t rate_episodes_ = -1;
};

std::string runStatusJson(const RunStatus& s);
// nullopt when the file is missing; throws std::runtime_error when it does not parse.
std::optional<RunStatus> readRunStatus(const std::string& path);

}  // namespace reach::agent
