// Starting, stopping, resuming and evaluating runs: each a reach-agent process.
#include <signal.h>

#include <chrono>
#include <ctime>

#include "reach/agent/experiment_config.h"
#include "web_app.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace reach::web {
namespace {

std::vector<std::string> stringList(const json& body, const char* key) {
  std::vector<std::string> out;
  const auto it = body.find(key);
  if (it == body.end() || it->is_null()) return out;
  if (!it->is_array()) throw BadRequest(std::string("'") + key + "' must be a list of strings");
  for (const auto& v : *it) {
    if (!v.is_string()) throw BadRequest(std::string("'") + key + "' must be a list of strings");
    out.push_back(v.get<std::string>());
  }
  return out;
}

std::optional<std::int64_t> positive(const json& body, const char* key) {
  const auto it = body.find(key);
  if (it == body.end() || it->is_null()) return std::nullopt;
  if (!it->is_number_integer() || it->get<std::int64_t>() <= 0)
    throw BadRequest(std::string("'") + key + "' must be a positive integer");
  return it->get<std::int64_t>();
}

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
    throw Conflict("a reach-agent process of this page still runs in " + dir.string());
}

void startRun(WebApp& app, const httplib::Request& req, httplib::Response& res) {
  const json body = jsonBody(req);
  if (!body.contains("config") || !body["config"].is_string())
    throw BadRequest("'config' must name an experiment config (GET /api/configs)");
  const std::string config = body["config"];
  const auto sets = stringList(body, "overrides");
  const auto episodes = positive(body, "episodes");
  const fs::path file = checkedConfig(app, config, sets, episodes);
  const std::string name =
      body.contains("name") && body["name"].is_string() && !body["name"].get<std::string>().empty()
          ? body["name"].get<std::string>()
          : defaultRunName(config);
  const fs::path dir = app.runs.runPath(name, false);
  if (fs::exists(dir)) {
    ensureIdle(app, name);
    throw Conflict("run '" + name + "' exists already; resume it or choose another name");
  }
  std::vector<std::string> args{"train", "--config", file.string(), "--out", dir.string()};
  if (episodes) args.insert(args.end(), {"--episodes", std::to_string(*episodes)});
  for (const auto& s : sets) args.insert(args.end(), {"--set", s});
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

void evaluateRun(WebApp& app, const httplib::Request& req, const std::string& run,
                 httplib::Response& res) {
  const json body = req.body.empty() ? json::object() : jsonBody(req);
  const auto episodes = positive(body, "episodes");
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
  s.Post("/api/runs", guarded([&](const auto& req, auto& res) { startRun(app, req, res); }));
  s.Post(R"(/api/runs/([^/]+)/stop)",
         guarded([&](const auto& req, auto& res) { stopRun(app, req.matches[1].str(), res); }));
  s.Post(R"(/api/runs/([^/]+)/resume)",
         guarded([&](const auto& req, auto& res) { resumeRun(app, req.matches[1].str(), res); }));
  s.Post(R"(/api/runs/([^/]+)/eval)", guarded([&](const auto& req, auto& res) {
           evaluateRun(app, req, req.matches[1].str(), res);
         }));
}

}  // namespace reach::web
