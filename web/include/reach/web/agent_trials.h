#pragma once
// POST /api/try: a run's latest checkpoint acts on a target the user chose, on reach-server,
// and the page gets the movement the server simulated, the distance and a top-view frame.
// Loaded agents are kept (a checkpoint with its replay takes a while to load) until the run
// writes a newer checkpoint.
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "reach/common/rpc_security.h"

namespace reach::agent {
struct CheckpointAgent;
class ReachEnvProvider;
}  // namespace reach::agent

namespace reach::web {

class RunsFolder;
class SimClient;

inline constexpr double kTrajectoryRateHz = 60.0;

class AgentTrials {
 public:
  AgentTrials(const RunsFolder& runs, SimClient& sim, std::string server,
              rpc::ClientSecurity security);
  ~AgentTrials();
  // The /api/try body -> its answer (web/API.md); throws HttpError for a bad request.
  nlohmann::json run(const nlohmann::json& request);

 private:
  agent::CheckpointAgent& agentFor(const std::string& run, bool refine);
  const RunsFolder& runs_;
  SimClient& sim_;
  std::unique_ptr<agent::ReachEnvProvider> envs_;
  std::mutex mu_;  // one trial at a time: an agent's act() is not reentrant
  std::map<std::string, std::unique_ptr<agent::CheckpointAgent>> agents_;
};

}  // namespace reach::web
