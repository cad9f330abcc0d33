#include "reach/agent/run_status.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "reach/common/atomic_file.h"

namespace reach::agent {

std::string runStatusPathOf(const std::string& out_dir) {
  return (std::filesystem::path(out_dir) / "status.json").string();
}

RunStatusFile::RunStatusFile(const std::string& out_dir) : path_(runStatusPathOf(out_dir)) {
  status_.pid = ::getpid();
  write();
}

void RunStatusFile::setExperiment(std::string name, std::string algorithm) {
  status_.experiment = std::move(name);
  status_.algorithm = std::move(algorithm);
  write();
}

void RunStatusFile::update(const ProgressInfo& info, double wall_time_s, bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_write_ < kStatusInterval) return;
  // The rate over windows of about two seconds: steady, yet it follows a curriculum stage's
  // change of pace.
  if (rate_episodes_ < 0) {
    rate_since_ = now;
    rate_episodes_ = info.episodes;
  } else if (const double dt = std::chrono::duration<double>(now - rate_since_).count();
             dt >= 2.0 || (force && dt > 0.0)) {
    status_.episodes_per_s = static_cast<double>(info.episodes - rate_episodes_) / dt;
    rate_since_ = now;
    rate_episodes_ = info.episodes;
  }
  status_.progress = info;
  status_.wall_time_s = wall_time_s;
  last_write_ = now;
  write();
}

void RunStatusFile::finish(const std::string& state, const std::string& error) noexcept {
  try {
    status_.state = state;
    status_.error = error;
    write();
  } catch (const std::exception& e) {
    // Called from error handlers: the error that ends the run must not be lost to this one.
    std::fprintf(stderr, "reach-agent: cannot record the run's state '%s' in %s: %s\n",
                 state.c_str(), path_.c_str(), e.what());
  }
}

void RunStatusFile::write() { writeFileAtomically(path_, runStatusJson(status_), false); }

std::string runStatusJson(const RunStatus& s) {
  const ProgressInfo& p = s.progress;
  nlohmann::json j = {{"state", s.state},
                      {"pid", s.pid},
                      {"experiment", s.experiment},
                      {"algorithm", s.algorithm},
                      {"episodes", p.episodes},
                      {"total_episodes", p.total_episodes},
                      {"threshold", p.threshold},
                      {"rolling_success", p.rolling_success},
                      {"rolling_distance", p.rolling_distance},
                      {"stage", p.stage},
                      {"stages", p.stages},
                      {"episodes_per_s", s.episodes_per_s},
                      {"wall_time_s", s.wall_time_s}};
  if (!s.error.empty()) j["error"] = s.error;
  // Names and messages may carry bytes from files that are not UTF-8: U+FFFD, not a throw.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

namespace {

// A status file is written by a trainer, but anything may sit in a runs folder.
void checkRanges(const std::string& path, const RunStatus& s) {
  const ProgressInfo& p = s.progress;
  const bool known = s.state == "running" || s.state == "evaluating" || s.state == "finished" ||
                     s.state == "interrupted" || s.state == "failed";
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!known || s.pid <= 0 || p.episodes < 0 || p.total_episodes < 0 || p.stage < 0 ||
      p.stages < 0 || !finite(p.threshold) || !finite(p.rolling_success) ||
      !finite(p.rolling_distance) || !finite(s.episodes_per_s) || !finite(s.wall_time_s)) {
    throw std::runtime_error(path + ": a value out of range (state '" + s.state + "', pid " +
                             std::to_string(s.pid) + ")");
  }
}

}  // namespace

std::optional<RunStatus> readRunStatus(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  try {
    const nlohmann::json j = nlohmann::json::parse(text.str());
    RunStatus s;
    s.state = j.at("state").get<std::string>();
    s.pid = j.at("pid").get<pid_t>();
    s.experiment = j.value("experiment", "");
    s.algorithm = j.value("algorithm", "");
    ProgressInfo& p = s.progress;
    p.episodes = j.at("episodes").get<std::int64_t>();
    p.total_episodes = j.at("total_episodes").get<std::int64_t>();
    p.threshold = j.at("threshold").get<double>();
    p.rolling_success = j.at("rolling_success").get<double>();
    p.rolling_distance = j.at("rolling_distance").get<double>();
    p.stage = j.at("stage").get<int>();
    p.stages = j.at("stages").get<int>();
    s.episodes_per_s = j.at("episodes_per_s").get<double>();
    s.wall_time_s = j.at("wall_time_s").get<double>();
    s.error = j.value("error", "");
    checkRanges(path, s);
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not a run status file (" + e.what() + ")");
  }
}

}  // namespace reach::agent
