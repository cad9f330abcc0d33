#pragma once
// The reach-agent processes that reach-web starts for the page (train, resume, eval), one at a
// time per run, each writing everything it prints to RUN/web.log. They are stopped with
// SIGTERM (a trainer checkpoints first) when reach-web exits.
#include <sys/types.h>

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace reach {
class ChildProcess;
}

namespace reach::web {

class TrainerProcesses {
 public:
  // reach_agent: the executable; server: the reach-server address every process uses.
  TrainerProcesses(std::string reach_agent, std::string server);
  ~TrainerProcesses();

  // Starts `reach-agent args...` for the run in run_dir; false if one of ours still runs there.
  bool start(const std::filesystem::path& run_dir, const std::vector<std::string>& args);
  // Whether a process that reach-web started for this run still runs.
  bool running(const std::filesystem::path& run_dir);
  const std::string& server() const { return server_; }

 private:
  struct Entry;
  std::string reach_agent_, server_;
  std::mutex mu_;
  std::map<std::string, std::unique_ptr<Entry>> procs_;
};

}  // namespace reach::web
