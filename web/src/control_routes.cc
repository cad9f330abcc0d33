// Starting, stopping, resuming and evaluating runs: each a reach-agent process.
#include <signal.h>

#include <chrono>
#include <ctime>

#include "reach/agent/experiment_config.h"
#include "reach/web/request_checks.h"
#include "web_app.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace reach::web {
namespace {

std::string defaultRunName(const std::string& config) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return config + "-" + stamp;
}

// The config file with the overrides must parse before a process is started for it.
fs::path checkedConfig(const WebApp& app, const std::string& name,
                       const std::vector<std::string>& sets, std::optional<std::int64_t> episodes) {
  if (!isValidRunName(name))
    throw BadRequest("'config' must name a file of rl_client/experiments/");
  const fs::path file = app.source_root / "rl_client" / "experiments" / (name + ".yaml");
  if (!fs::is_regular_file(file)) throw NotFound("no experiment config '" + name + "'");
  try {
    const std::string yaml = agent::readTextFile(file.string());
    std::vector<std::string> all = sets;
    if (episodes)
      all.push_back(agent::totalEpisodesOverride(agent::applyOverrides(yaml, sets), *episodes));
    agent::parseExperimentConfig(agent::applyOverrides(yaml, all));
  } catch (const std::exception& e) {
    throw Unprocessable(name + ".yaml with the overrides does not parse: " + e.what());
  }
  return file;
}

void ensureIdle(WebApp& app, const std::string& run) {
  if (const auto pid = app.runs.runningPid(run))
    throw Conflict("run '" + run + "' is running (pid " + std::to_string(*pid) +
                   "); stop it first");
  if (app.processes.running(app.runs.runPath(run)))
    throw Conflict("run '" + run + "' has a reach-agent process of this page running; wait for it");
}

void launch(WebApp& app, const fs::path& dir, std::vector<std::string> args) {
  args.insert(args.end(), {"--server", app.processes.server()});
  if (!app.processes.start(dir, args))
    throw Conflict("a reach-agent process of this page still runs in " + dir.filename().string());
}

void startRun(WebApp& app, const std::string& body, httplib::Response& res) {
  // Every field is checked and bounded before the config parser sees the overrides.
  const StartRequest r = parseStartRequest(parseJsonObject(body));
  const fs::path file = checkedConfig(app, r.config, r.overrides, r.episodes);
  const std::string name = r.name.empty() ? defaultRunName(r.config) : r.name;
  const fs::path dir = app.runs.runPath(name, false);
  if (fs::exists(dir)) {
    ensureIdle(app, name);
    throw Conflict("run '" + name + "' exists already; resume it or choose another name");
  }
  std::vector<std::string> args{"train", "--config", file.string(), "--out", dir.string()};
  if (r.episodes) args.insert(args.end(), {"--episodes", std::to_string(*r.episodes)});
  for (const auto& s : r.overrides) args.insert(args.end(), {"--set", s});
  launch(app, dir, args);
  sendJson(res, {{"name", name}}, 201);
}

void stopRun(WebApp& app, const std::string& run, httplib::Response& res) {
  const auto pid = app.runs.runningPid(run);
  if (!pid) throw Conflict("run '" + run + "' is not running");
  // SIGINT: the trainer finishes its step, writes a checkpoint and exits.
  if (::kill(*pid, SIGINT) != 0) throw Conflict("run '" + run + "' stopped meanwhile");
  sendJson(res, {{"name", run}, {"signalled", *pid}}, 202);
}

void resumeRun(WebApp& app, const std::string& run, httplib::Response& res) {
  ensureIdle(app, run);
  const json r = app.runs.run(run);
  if (r["checkpoint_episodes"].is_null())
    throw Conflict("run '" + run + "' has no checkpoint to resume");
  launch(app, app.runs.runPath(run),
         {"train", "--resume", "--out", app.runs.runPath(run).string()});
  sendJson(res, {{"name", run}}, 202);
}

void evaluateRun(WebApp& app, const std::string& body, const std::string& run,
                 httplib::Response& res) {
  const auto episodes = parseEvalEpisodes(body.empty() ? json::object() : parseJsonObject(body));
  ensureIdle(app, run);
  if (app.runs.run(run)["checkpoint_episodes"].is_null())
    throw Conflict("run '" + run + "' has no checkpoint to evaluate");
  std::vector<std::string> args{"eval", "--checkpoint", app.runs.runPath(run).string()};
  if (episodes) args.insert(args.end(), {"--episodes", std::to_string(*episodes)});
  launch(app, app.runs.runPath(run), args);
  sendJson(res, {{"name", run}}, 202);
}

}  // namespace

void addControlRoutes(httplib::Server& s, WebApp& app) {
  // Each takes a body (stop and resume ignore it): read and bounded like every other.
  s.Post("/api/runs", withBody([&](const auto&, const std::string& body, auto& res) {
           startRun(app, body, res);
         }));
  s.Post(R"(/api/runs/([^/]+)/stop)", withBody([&](const auto& req, const std::string&, auto& res) {
           stopRun(app, req.matches[1].str(), res);
         }));
  s.Post(R"(/api/runs/([^/]+)/resume)",
         withBody([&](const auto& req, const std::string&, auto& res) {
           resumeRun(app, req.matches[1].str(), res);
         }));
  s.Post(R"(/api/runs/([^/]+)/eval)",
         withBody([&](const auto& req, const std::string& body, auto& res) {
           evaluateRun(app, body, req.matches[1].str(), res);
         }));
}

}  // namespace reach::web
