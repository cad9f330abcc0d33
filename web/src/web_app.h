#pragma once
// Inside reach-web: what the routes share, and the small HTTP helpers they use.
#include <httplib.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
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

inline constexpr const char* kBodyTooLarge = "the request body is larger than 1 MiB";

// JSON text that never throws: a request's path is bytes, and an error message that repeats
// it would otherwise make dump() throw on invalid UTF-8 (GET /%FF ended reach-web that way);
// such bytes become U+FFFD.
std::string jsonText(const nlohmann::json& value);
void sendJson(httplib::Response& res, const nlohmann::json& body, int status = 200);
void sendError(httplib::Response& res, int status, const std::string& message);
// As sendError, and the connection is closed after the answer: for a request whose body was
// not read to its end (what follows it on the connection is not a request).
void sendErrorAndClose(httplib::Response& res, int status, const std::string& message);
// Whether the request says a body follows its headers.
bool carriesBody(const httplib::Request& req);
// Why a request is refused before routing: its status and the message of its JSON error.
struct Refusal {
  int status;
  std::string message;
};
// DNS rebinding (request_origin.cc), for a reach-web that listens on loopback: 403 unless the
// request has one Host header and it names a loopback host (127.0.0.0/8, [::1], localhost or
// *.localhost, with any port or none).
std::optional<Refusal> foreignHostRefusal(const httplib::Request& req);
// Cross-site request forgery (request_origin.cc): a POST, PUT, DELETE or PATCH is refused
// with 403 when its Origin is not the Host it was sent to (`null` included) or its
// Sec-Fetch-Site is cross-site, and with 415 when its body (or declared Content-Type) is not
// application/json. Requests without Origin (curl, scripts) and every GET pass.
std::optional<Refusal> crossSiteRefusal(const httplib::Request& req);
// Runs a route, answering any HttpError (and anything unexpected, as a 500) as JSON.
httplib::Server::Handler guarded(
    std::function<void(const httplib::Request&, httplib::Response&)> f);
// A route that takes a body (request_body.cc): it gets the body once it has been read, at most
// kMaxBodyBytes of it (413 beyond, whatever the transfer or content encoding), and runs
// guarded.
using BodyHandler =
    std::function<void(const httplib::Request&, const std::string& body, httplib::Response&)>;
httplib::Server::HandlerWithContentReader withBody(BodyHandler f);

void addApiRoutes(httplib::Server& server, WebApp& app);
void addControlRoutes(httplib::Server& server, WebApp& app);
void addLiveUpdates(httplib::Server& server, WebApp& app);

}  // namespace reach::web
