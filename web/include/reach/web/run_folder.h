#pragma once
// The runs folder as reach-web shows it: each subfolder that reach-agent train --out wrote,
// its state and progress (status.json), learning curve (metrics.csv), evaluation
// (eval/eval.json) and log. Names and file paths from requests are checked here: nothing
// outside the runs folder is ever read, whatever `..`, absolute paths or symlinks say.
#include <sys/types.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "reach/web/http_errors.h"

namespace reach::web {

// [A-Za-z0-9._-]+, neither "." nor "..", at most 128 characters.
bool isValidRunName(std::string_view name);

// The log reach-web's trainer processes write into their run folder.
inline constexpr const char* kWebLog = "web.log";

class RunsFolder {
 public:
  explicit RunsFolder(std::filesystem::path root);
  const std::filesystem::path& root() const { return root_; }

  // Throws BadRequest for an invalid name; NotFound for a missing run unless !must_exist.
  std::filesystem::path runPath(std::string_view name, bool must_exist = true) const;
  // A file inside a run: relative, no "..", resolving (symlinks followed) inside the run.
  std::filesystem::path runFile(std::string_view name, std::string_view relative) const;

  // Every run, newest first: the Run objects of web/API.md.
  nlohmann::json list() const;
  // A run's Run object. Each viewer of a run asks for it whenever the trainer reports (10/s),
  // so it is kept until one of the files it comes from changes (or its trainer ends).
  nlohmann::json run(std::string_view name) const;
  // run() plus config, metrics, evaluation and log tail.
  nlohmann::json detail(std::string_view name) const;
  // The pid of the trainer that is writing the run now, if any.
  std::optional<pid_t> runningPid(std::string_view name) const;

 private:
  // A file as it was when a Run object was read from it (all zero: missing). The trainer
  // replaces its files by renaming, so a new version has a new inode.
  struct Stamp {
    std::uint64_t inode = 0, size = 0;
    std::int64_t mtime_ns = 0;
    bool operator==(const Stamp&) const = default;
  };
  struct Cached {
    std::vector<Stamp> from;  // status.json, the checkpoint's manifest, eval/eval.json
    nlohmann::json run;
    std::optional<pid_t> trainer;  // the pid of a running or evaluating status
    bool alive = false;            // whether that trainer lived
  };
  static std::vector<Stamp> stampsOf(const std::filesystem::path& dir);
  // A message with the runs folder's absolute path taken out of the paths it names.
  std::string relativeToRoot(std::string message) const;
  nlohmann::json readRun(const std::filesystem::path& dir, std::string_view name,
                         Cached& cached) const;
  std::filesystem::path root_;
  mutable std::mutex mu_;
  mutable std::map<std::string, Cached, std::less<>> cache_;
};

// metrics.csv rows from byte offset `from` on as JSON objects; `from` moves to the end of the
// last complete line (a row being written is left for the next call).
nlohmann::json readMetricsFrom(const std::filesystem::path& csv, std::uintmax_t& from);
// Up to max_bytes of a file from offset `from`; `from` moves on.
std::string readFrom(const std::filesystem::path& file, std::uintmax_t& from,
                     std::size_t max_bytes = 1 << 16);

}  // namespace reach::web
