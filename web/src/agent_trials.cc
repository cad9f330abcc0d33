#include "reach/web/agent_trials.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "reach/agent/checkpoint.h"
#include "reach/agent/reach_env_provider.h"
#include "reach/agent/trainer.h"
#include "reach/agent/watched_episode.h"
#include "reach/web/base64.h"
#include "reach/web/request_checks.h"
#include "reach/web/run_folder.h"
#include "reach/web/sim_client.h"

using nlohmann::json;

namespace reach::web {
namespace {

void checkOnTable(const TableArea& t, double x, double y) {
  if (x < t.min_x || x > t.max_x || y < t.min_y || y > t.max_y) {
    throw BadRequest("target (" + std::to_string(x) + ", " + std::to_string(y) +
                     ") is off the table: x in [" + std::to_string(t.min_x) + ", " +
                     std::to_string(t.max_x) + "], y in [" + std::to_string(t.min_y) + ", " +
                     std::to_string(t.max_y) + "]");
  }
  if (std::hypot(x - t.base_x, y - t.base_y) < t.base_radius) {
    throw BadRequest("target is inside the circle around the robot base (radius " +
                     std::to_string(t.base_radius) + " m), where no target spawns");
  }
}

json xyz(const std::array<double, 3>& p) { return json::array({p[0], p[1], p[2]}); }

json trajectoryJson(const agent::WatchedEpisode& w) {
  json frames = json::array();
  for (const TrajectoryPoint& p : w.trajectory) {
    frames.push_back({{"t", p.t},
                      {"q", p.q},
                      {"ee", xyz(p.end_effector)},
                      {"cylinder", xyz(p.cylinder)},
                      {"cylinder_axis", xyz(p.cylinder_axis)}});
  }
  return {{"rate_hz", w.rate_hz}, {"frames", frames}};
}

}  // namespace

AgentTrials::AgentTrials(const RunsFolder& runs, SimClient& sim, std::string server,
                         rpc::ClientSecurity security)
    : runs_(runs),
      sim_(sim),
      envs_(std::make_unique<agent::ReachEnvProvider>(std::vector<std::string>{std::move(server)},
                                                      std::move(security))) {}

AgentTrials::~AgentTrials() = default;

agent::CheckpointAgent& AgentTrials::agentFor(const std::string& run, bool refine) {
  const auto dir = runs_.runPath(run);
  const auto latest = agent::CheckpointDir(agent::checkpointDirOf(dir.string())).latest();
  if (!latest) throw NotFound("run '" + run + "' has no checkpoint yet");
  const std::string key =
      dir.string() + "@" + std::to_string(latest->episodes) + (refine ? "" : "/policy");
  auto& slot = agents_[key];
  if (!slot) {
    for (auto it = agents_.begin(); it != agents_.end();) {  // older checkpoints of the run
      it = it->first.starts_with(dir.string() + "@") && it->first != key ? agents_.erase(it)
                                                                         : std::next(it);
    }
    slot = std::make_unique<agent::CheckpointAgent>(agent::loadCheckpointAgent(
        dir.string(), *envs_, refine ? std::nullopt : std::optional<int>(0)));
  }
  return *slot;
}

json AgentTrials::run(const json& body) {
  const TryRequest r = parseTryRequest(body);
  const double x = r.x, y = r.y;
  const TableArea table = sim_.table();
  checkOnTable(table, x, y);

  std::lock_guard lock(mu_);
  agent::CheckpointAgent& a = agentFor(r.run, r.refine);
  agent::WatchedEpisode w;
  try {
    w = agent::watchEpisode(a, *envs_, {x, y, table.target_z}, kTrajectoryRateHz);
  } catch (const HttpError&) {
    throw;
  } catch (const std::exception& e) {
    throw ServerError(std::string("the episode failed: ") + e.what());
  }
  const std::vector<double> final_q =
      w.trajectory.empty() ? std::vector<double>{} : w.trajectory.back().q;
  return {{"run", r.run},
          {"target", xyz(w.target)},
          {"achieved", xyz(w.achieved)},
          {"distance", w.distance},
          {"success", w.success},
          {"threshold", w.threshold},
          {"steps", w.steps},
          {"trajectory", trajectoryJson(w)},
          {"camera_png", final_q.empty() ? "" : base64(sim_.topViewPng(x, y, final_q))}};
}

}  // namespace reach::web
