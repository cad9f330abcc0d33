#pragma once
// Training progress for people: a live single-line bar when the stream is a terminal, plain
// log lines every few seconds otherwise (CI logs, pipes).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace reach::agent {

struct ProgressInfo {
  std::int64_t episodes = 0, total_episodes = 0;
  double threshold = 0.0, rolling_success = 0.0, rolling_distance = 0.0;
  int stage = 0, stages = 1;
};

class ProgressDisplay {
 public:
  // interactive: redraw one line (use isatty); otherwise a line every log_interval.
  ProgressDisplay(std::FILE* out, bool interactive,
                  std::chrono::milliseconds log_interval = std::chrono::seconds(5));
  // Cheap when called often: draws at most ~10 times a second.
  void update(const ProgressInfo& info);
  // The final state, ending the live line.
  void finish(const ProgressInfo& info);
  // The text of one update (exposed for tests).
  std::string render(const ProgressInfo& info, double elapsed_s, int bar_width) const;

 private:
  void draw(const ProgressInfo& info, std::chrono::steady_clock::time_point now);
  std::FILE* out_;
  bool interactive_;
  std::chrono::milliseconds interval_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::int64_t start_episodes_ = -1;
  bool drawn_ = false;
};

}  // namespace reach::agent
