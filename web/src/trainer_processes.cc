#include "reach/web/trainer_processes.h"

#include <chrono>
#include <fstream>

#include "reach/common/child_process.h"
#include "reach/web/run_folder.h"

namespace reach::web {

struct TrainerProcesses::Entry {
  std::shared_ptr<std::ofstream> log;
  std::unique_ptr<ChildProcess> process;
};

TrainerProcesses::TrainerProcesses(std::string reach_agent, std::string server)
    : reach_agent_(std::move(reach_agent)), server_(std::move(server)) {}

TrainerProcesses::~TrainerProcesses() {
  std::lock_guard lock(mu_);
  // SIGTERM: a trainer writes its checkpoint before it exits (and may be resumed later).
  for (auto& [dir, e] : procs_) e->process->terminate(std::chrono::seconds(20));
}

bool TrainerProcesses::running(const std::filesystem::path& run_dir) {
  std::lock_guard lock(mu_);
  const auto it = procs_.find(run_dir.string());
  return it != procs_.end() && it->second->process->running();
}

bool TrainerProcesses::start(const std::filesystem::path& run_dir,
                             const std::vector<std::string>& args) {
  std::lock_guard lock(mu_);
  const auto it = procs_.find(run_dir.string());
  if (it != procs_.end() && it->second->process->running()) return false;
  std::filesystem::create_directories(run_dir);
  auto entry = std::make_unique<Entry>();
  entry->log = std::make_shared<std::ofstream>(run_dir / kWebLog, std::ios::app | std::ios::binary);
  *entry->log << "$ reach-agent";
  for (const auto& a : args) *entry->log << ' ' << a;
  *entry->log << std::endl;
  ChildProcess::Options o;
  o.capture_stderr = true;
  o.max_recorded_lines = 200;
  // Each line reaches the file at once: the page streams it from there.
  o.on_line = [log = entry->log](std::string_view line) {
    log->write(line.data(), static_cast<std::streamsize>(line.size()));
    *log << std::endl;
  };
  entry->process = ChildProcess::start(reach_agent_, args, std::move(o));
  // Only a process that started gets a slot: an empty one (a start that threw) was
  // dereferenced by the next request for the run.
  procs_.insert_or_assign(run_dir.string(), std::move(entry));
  return true;
}

}  // namespace reach::web
