#include "reach/agent/training_metrics.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>

namespace reach::agent {

void RollingStats::add(bool success, double distance) {
  success_.push_back(success ? 1 : 0);
  distance_.push_back(distance);
  success_sum_ += success ? 1 : 0;
  distance_sum_ += distance;
  if (static_cast<int>(success_.size()) > window_) {
    success_sum_ -= success_.front();
    distance_sum_ -= distance_.front();
    success_.pop_front();
    distance_.pop_front();
  }
}

double RollingStats::successRate() const {
  return success_.empty() ? 0.0 : static_cast<double>(success_sum_) / success_.size();
}

double RollingStats::meanDistance() const {
  return distance_.empty() ? 0.0 : distance_sum_ / distance_.size();
}

void RollingStats::save(nn::BinaryWriter& w) const {
  w.tag("rolling-stats");
  w.pod(static_cast<std::int32_t>(window_));
  w.pod(static_cast<std::int32_t>(success_.size()));
  for (std::size_t i = 0; i < success_.size(); ++i) {
    w.pod(success_[i]);
    w.pod(distance_[i]);
  }
}

void RollingStats::load(nn::BinaryReader& r) {
  r.expectTag("rolling-stats");
  window_ = r.pod<std::int32_t>();
  const int n = r.pod<std::int32_t>();
  if (window_ < 1 || n < 0 || n > window_) {
    throw std::runtime_error("rolling-stats: window " + std::to_string(window_) + " holding " +
                             std::to_string(n) + " episodes");
  }
  success_.clear();
  distance_.clear();
  success_sum_ = 0;
  distance_sum_ = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto s = r.pod<std::uint8_t>();
    const auto d = r.pod<double>();
    if (!(d >= 0.0) || !std::isfinite(d)) throw std::runtime_error("rolling-stats: bad distance");
    add(s != 0, d);
  }
}

MetricsCsv::MetricsCsv(const std::string& path, std::optional<std::uint64_t> resume_length)
    : path_(path) {
  if (resume_length && std::filesystem::exists(path) &&
      std::filesystem::file_size(path) >= *resume_length) {
    std::filesystem::resize_file(path, *resume_length);
    out_.open(path, std::ios::binary | std::ios::app);
    length_ = *resume_length;
  } else {
    out_.open(path, std::ios::binary | std::ios::trunc);
    out_ << kHeader << '\n';
    length_ = std::string_view(kHeader).size() + 1;
  }
  if (!out_) throw std::runtime_error("cannot write " + path);
  out_.flush();
}

void MetricsCsv::append(const MetricsRow& row) {
  char line[256];
  const int n =
      std::snprintf(line, sizeof(line), "%lld,%lld,%lld,%.4f,%.4f,%.5f,%.3f\n",
                    static_cast<long long>(row.episode), static_cast<long long>(row.env_steps),
                    static_cast<long long>(row.updates), row.threshold, row.rolling_success,
                    row.rolling_distance, row.wall_time_s);
  out_.write(line, n);
  out_.flush();
  // A full disk or a file size limit: say so, as the checkpoint writes do.
  if (!out_) throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  length_ += static_cast<std::uint64_t>(n);
}

std::vector<MetricsRow> readMetricsCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  if (!std::getline(in, line) || line != MetricsCsv::kHeader) {
    throw std::runtime_error(path + ": not a metrics CSV");
  }
  std::vector<MetricsRow> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    MetricsRow r;
    long long e = 0, s = 0, u = 0;
    if (std::sscanf(line.c_str(), "%lld,%lld,%lld,%lf,%lf,%lf,%lf", &e, &s, &u, &r.threshold,
                    &r.rolling_success, &r.rolling_distance, &r.wall_time_s) != 7) {
      throw std::runtime_error(path + ": bad row '" + line + "'");
    }
    r.episode = e;
    r.env_steps = s;
    r.updates = u;
    rows.push_back(r);
  }
  return rows;
}

}  // namespace reach::agent
