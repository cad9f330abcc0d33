#pragma once
// The runs folder as reach-web shows it: each subfolder that reach-agent train --out wrote,
// its state and progress (status.json), learning curve (metrics.csv), evaluation
// (eval/eval.json) and log. Names and file paths from requests are checked here: nothing
// outside the runs folder is ever read, whatever `..`, absolute paths or symlinks say.
#include <sys/types.h>

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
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
  nlohmann::json run(std::string_view name) const;
  // run() plus config, metrics, evaluation and log tail.
  nlohmann::json detail(std::string_view name) const;
  // The pid of the trainer that is writing the run now, if any.
  std::optional<pid_t> runningPid(std::string_view name) const;

 private:
  std::filesystem::path root_;
};

// metrics.csv rows from byte offset `from` on as JSON objects; `from` moves to the end of the
// last complete line (a row being written is left for the next call).
nlohmann::json readMetricsFrom(const std::filesystem::path& csv, std::uintmax_t& from);
// Up to max_bytes of a file from offset `from`; `from` moves on.
std::string readFrom(const std::filesystem::path& file, std::uintmax_t& from,
                     std::size_t max_bytes = 1 << 16);

}  // namespace reach::web
