#pragma once
// What the trainer reports while it runs: rolling success rate and distance over the last
// training episodes, and the per-run metrics CSV that the learning-curve picture is drawn from.
#include <cstdint>
#include <deque>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "reach/nn/binary_io.h"

namespace reach::agent {

class RollingStats {
 public:
  explicit RollingStats(int window = 100) : window_(window) {}
  void add(bool success, double distance);
  double successRate() const;
  double meanDistance() const;
  int size() const { return static_cast<int>(success_.size()); }
  void save(nn::BinaryWriter& w) const;
  void load(nn::BinaryReader& r);

 private:
  int window_;
  std::deque<std::uint8_t> success_;
  std::deque<double> distance_;
  int success_sum_ = 0;
  double distance_sum_ = 0.0;
};

struct MetricsRow {
  std::int64_t episode = 0;
  std::int64_t env_steps = 0;
  std::int64_t updates = 0;
  double threshold = 0.0;
  double rolling_success = 0.0;
  double rolling_distance = 0.0;
  double wall_time_s = 0.0;
};

// Appends rows to DIR/metrics.csv. On resume the file is cut back to the length it had at the
// checkpoint, so rows written after it (and lost with the stopped run) do not appear twice.
class MetricsCsv {
 public:
  static constexpr const char* kHeader =
      "episode,env_steps,updates,threshold,rolling_success,rolling_distance,wall_time_s";
  // Creates the file with its header (truncating an old one) unless resume_length is given.
  MetricsCsv(const std::string& path, std::optional<std::uint64_t> resume_length);
  void append(const MetricsRow& row);
  // Bytes written so far (stored in checkpoints).
  std::uint64_t length() const { return length_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
  std::uint64_t length_ = 0;
};

// Parses a metrics CSV (for the learning-curve picture); throws on a malformed file.
std::vector<MetricsRow> readMetricsCsv(const std::string& path);

}  // namespace reach::agent
