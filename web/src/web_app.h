#pragma once
// Inside reach-web: what the routes share, and the small HTTP helpers they use.
#include <httplib.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "reach/web/agent_trials.h"
#include "reach/web/run_folder.h"
#include "reach/web/sim_client.h"
#include "reach/web/trainer_processes.h"
#include "reach/web/web_server.h"

namespace reach::web {

struct WebApp {
  explicit WebApp(const WebOptions& o);
  WebOptions options;
  std::filesystem::path source_root;
  RunsFolder runs;
  SimClient sim;
  TrainerProcesses processes;
  AgentTrials trials;
};

void sendJson(httplib::Response& res, const nlohmann::json& body, int status = 200);
void sendError(httplib::Response& res, int status, const std::string& message);
// The request body as a JSON object; BadRequest says where it does not parse.
nlohmann::json jsonBody(const httplib::Request& req);
// Runs a route, answering any HttpError (and anything unexpected, as a 500) as JSON.
httplib::Server::Handler guarded(
    std::function<void(const httplib::Request&, httplib::Response&)> f);

void addApiRoutes(httplib::Server& server, WebApp& app);
void addControlRoutes(httplib::Server& server, WebApp& app);
void addLiveUpdates(httplib::Server& server, WebApp& app);

}  // namespace reach::web
