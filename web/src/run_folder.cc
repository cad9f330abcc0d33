#include "reach/web/run_folder.h"

#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "reach/agent/checkpoint.h"
#include "reach/agent/run_status.h"
#include "reach/agent/trainer.h"
#include "reach/web/request_checks.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace reach::web {
namespace {

std::string readWhole(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A pid names the trainer only while that process lives and is a reach-agent (pids are
// reused).
bool isTrainer(pid_t pid) {
  if (pid <= 0 || ::kill(pid, 0) != 0) return false;
  const std::string cmdline = readWhole("/proc/" + std::to_string(pid) + "/cmdline");
  return cmdline.find("reach-agent") != std::string::npos;
}

bool active(const agent::RunStatus& s) { return s.state == "running" || s.state == "evaluating"; }

// The run's status, and whether a trainer is behind it. A trainer writes its final state just
// before it exits, so a status read before that write and a check of the process after the exit
// would take a clean stop for a crash: once the trainer is found gone, the file is read again.
std::optional<agent::RunStatus> readStatus(const fs::path& dir, bool* trainer_alive) {
  const std::string path = agent::runStatusPathOf(dir.string());
  auto status = agent::readRunStatus(path);
  *trainer_alive = status && active(*status) && isTrainer(status->pid);
  if (status && active(*status) && !*trainer_alive) {
    status = agent::readRunStatus(path);
    *trainer_alive = status && active(*status) && isTrainer(status->pid);
  }
  return status;
}

bool inside(const fs::path& root, const fs::path& p) {
  const auto [r, q] = std::mismatch(root.begin(), root.end(), p.begin(), p.end());
  return r == root.end();
}

// The status file's progress fields (its other fields are the Run's own).
json progressJson(const agent::RunStatus& s) {
  json p = json::parse(agent::runStatusJson(s));
  for (const char* own : {"state", "pid", "experiment", "algorithm", "error"}) p.erase(own);
  return p;
}

fs::file_time_type lastChange(const fs::path& dir) {
  std::error_code ec;
  fs::file_time_type t = fs::last_write_time(dir, ec);
  for (const char* f : {"status.json", "metrics.csv"}) {
    const auto ft = fs::last_write_time(dir / f, ec);
    if (!ec) t = std::max(t, ft);
  }
  return t;
}

json metricsRow(const std::vector<std::string>& header, const std::string& line) {
  json row = json::object();
  std::stringstream in(line);
  std::string cell;
  for (std::size_t i = 0; i < header.size() && std::getline(in, cell, ','); ++i) {
    try {
      row[header[i]] = std::stod(cell);
    } catch (const std::exception&) {
      row[header[i]] = nullptr;
    }
  }
  return row;
}

}  // namespace

bool isValidRunName(std::string_view name) {
  if (name.empty() || name.size() > 128 || name == "." || name == "..") return false;
  return std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '.' || c == '_' || c == '-';
  });
}

RunsFolder::RunsFolder(fs::path root) : root_(fs::weakly_canonical(fs::absolute(root))) {}

fs::path RunsFolder::runPath(std::string_view name, bool must_exist) const {
  if (!isValidRunName(name)) {
    throw BadRequest("run name '" + std::string(name) +
                     "' is not allowed: use letters, digits, '.', '_' and '-' only");
  }
  fs::path p = root_ / std::string(name);
  if (must_exist) {
    std::error_code ec;
    // A symlinked run folder may point anywhere: only real folders inside the root count.
    if (!fs::is_directory(fs::symlink_status(p, ec)))
      throw NotFound("no run '" + std::string(name) + "' in " + root_.filename().string());
  }
  return p;
}

fs::path RunsFolder::runFile(std::string_view name, std::string_view relative) const {
  const fs::path dir = runPath(name);
  checkRunFilePath(relative);
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(dir / fs::path(relative), ec);
  if (ec || !inside(fs::weakly_canonical(dir), real)) {
    throw BadRequest("file path '" + std::string(relative) + "' leads outside the run folder");
  }
  if (!fs::is_regular_file(real, ec))
    throw NotFound("run '" + std::string(name) + "' has no file " + std::string(relative));
  return real;
}

std::optional<pid_t> RunsFolder::runningPid(std::string_view name) const {
  bool alive = false;
  const auto status = readStatus(runPath(name), &alive);
  if (!alive) return {};
  return status->pid;
}

std::string RunsFolder::relativeToRoot(std::string message) const {
  const std::string prefix = root_.string() + "/";
  for (auto at = message.find(prefix); at != std::string::npos; at = message.find(prefix, at))
    message.erase(at, prefix.size());
  return message;
}

std::vector<RunsFolder::Stamp> RunsFolder::stampsOf(const fs::path& dir) {
  std::vector<Stamp> out;
  for (const fs::path& p : {fs::path(agent::runStatusPathOf(dir.string())),
                            fs::path(agent::checkpointDirOf(dir.string())) / "MANIFEST.json",
                            dir / "eval" / "eval.json"}) {
    struct stat st {};
    Stamp s;
    if (::stat(p.c_str(), &st) == 0) {
      s = {static_cast<std::uint64_t>(st.st_ino), static_cast<std::uint64_t>(st.st_size),
           static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec};
    }
    out.push_back(s);
  }
  return out;
}

json RunsFolder::run(std::string_view name) const {
  const fs::path dir = runPath(name);
  Cached fresh;
  fresh.from = stampsOf(dir);
  {
    std::lock_guard lock(mu_);
    const auto it = cache_.find(name);
    // A trainer that died wrote nothing: its liveness is looked at again on every call.
    if (it != cache_.end() && it->second.from == fresh.from &&
        (!it->second.trainer || isTrainer(*it->second.trainer) == it->second.alive))
      return it->second.run;
  }
  fresh.run = readRun(dir, name, fresh);
  json r = fresh.run;
  std::lock_guard lock(mu_);
  cache_.insert_or_assign(std::string(name), std::move(fresh));
  return r;
}

json RunsFolder::readRun(const fs::path& dir, std::string_view name, Cached& cached) const {
  json r = {{"name", std::string(name)}, {"progress", nullptr}, {"pid", nullptr}};
  std::optional<agent::RunStatus> status;
  bool alive = false;
  try {
    status = readStatus(dir, &alive);
  } catch (const std::exception& e) {
    r["error"] = relativeToRoot(e.what());
  }
  const bool has_eval = fs::exists(dir / "eval" / "eval.json");
  // The manifest alone (peek): reading and checksumming the checkpoint's megabytes for every
  // status took 16 ms; the trainer checks the files when it loads them.
  std::optional<agent::CheckpointFiles> checkpoint;
  try {
    checkpoint = agent::CheckpointDir(agent::checkpointDirOf(dir.string())).peek();
  } catch (const std::exception& e) {
    r["error"] = "checkpoint: " + relativeToRoot(e.what());
  }
  std::string state = has_eval ? "finished" : checkpoint ? "interrupted" : "new";
  if (status) {
    state = status->state;
    r["experiment"] = status->experiment;
    r["algorithm"] = status->algorithm;
    r["progress"] = progressJson(*status);
    if (!status->error.empty()) r["error"] = status->error;
    if (active(*status)) {
      cached.trainer = status->pid;
      cached.alive = alive;
      if (alive) {
        r["pid"] = status->pid;
      } else {
        state = "failed";
        r["error"] = "the trainer (pid " + std::to_string(status->pid) +
                     ") ended without saying so (killed?); resume it from its last checkpoint";
      }
    }
  }
  r["state"] = state;
  r["has_eval"] = has_eval;
  r["checkpoint_episodes"] = checkpoint ? json(checkpoint->episodes) : json(nullptr);
  return r;
}

json RunsFolder::list() const {
  std::vector<std::pair<fs::file_time_type, std::string>> runs;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root_, ec)) {
    const std::string name = e.path().filename().string();
    if (!isValidRunName(name) || !e.is_directory() || e.is_symlink()) continue;
    runs.emplace_back(lastChange(e.path()), name);
  }
  std::sort(runs.begin(), runs.end(), std::greater<>());
  json out = json::array();
  for (const auto& [t, name] : runs) out.push_back(run(name));
  // Runs that were deleted leave the cache.
  std::lock_guard lock(mu_);
  std::erase_if(cache_, [&](const auto& entry) {
    return std::none_of(runs.begin(), runs.end(),
                        [&](const auto& listed) { return listed.second == entry.first; });
  });
  return {{"runs", out}};
}

json RunsFolder::detail(std::string_view name) const {
  json r = run(name);
  const fs::path dir = runPath(name);
  r["config_yaml"] = nullptr;
  try {
    if (const auto files = agent::CheckpointDir(agent::checkpointDirOf(dir.string())).peek())
      r["config_yaml"] = readWhole(files->config);
  } catch (const std::exception&) {
  }
  std::uintmax_t from = 0;
  r["metrics"] = readMetricsFrom(dir / "metrics.csv", from);
  r["eval"] = nullptr;
  r["eval_markdown"] = nullptr;
  if (fs::exists(dir / "eval" / "eval.json")) {
    r["eval"] = json::parse(readWhole(dir / "eval" / "eval.json"), nullptr, false);
    if (r["eval"].is_discarded()) r["eval"] = nullptr;
  }
  if (fs::exists(dir / "eval" / "eval.md"))
    r["eval_markdown"] = readWhole(dir / "eval" / "eval.md");
  std::error_code ec;
  const auto size = fs::file_size(dir / kWebLog, ec);
  std::uintmax_t log_from = ec ? 0 : size - std::min<std::uintmax_t>(size, 1 << 16);
  r["log"] = ec ? "" : readFrom(dir / kWebLog, log_from);
  return r;
}

json readMetricsFrom(const fs::path& csv, std::uintmax_t& from) {
  json rows = json::array();
  std::ifstream in(csv, std::ios::binary);
  if (!in) return rows;
  std::string line;
  if (!std::getline(in, line) || in.eof()) return rows;  // not even a whole header yet
  std::vector<std::string> header;
  {
    std::stringstream h(line);
    for (std::string c; std::getline(h, c, ',');) header.push_back(c);
  }
  const std::uintmax_t body = static_cast<std::uintmax_t>(in.tellg());
  if (from < body) from = body;
  in.seekg(static_cast<std::streamoff>(from));
  while (std::getline(in, line)) {
    if (in.eof()) break;  // no newline yet: the trainer is still writing this row
    from += line.size() + 1;
    if (!line.empty()) rows.push_back(metricsRow(header, line));
  }
  return rows;
}

std::string readFrom(const fs::path& file, std::uintmax_t& from, std::size_t max_bytes) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return {};
  in.seekg(static_cast<std::streamoff>(from));
  std::string text(max_bytes, '\0');
  in.read(text.data(), static_cast<std::streamsize>(max_bytes));
  text.resize(static_cast<std::size_t>(in.gcount()));
  from += text.size();
  return text;
}

}  // namespace reach::web
