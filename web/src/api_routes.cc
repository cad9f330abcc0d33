// The reading routes of web/API.md and POST /api/try.
#include "reach/nn/binary_io.h"
#include "web_app.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace reach::web {
namespace {

std::string contentType(const fs::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".png") return "image/png";
  if (ext == ".json") return "application/json";
  if (ext == ".csv") return "text/csv";
  return "text/plain; charset=utf-8";
}

json configs(const fs::path& root) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root / "rl_client" / "experiments", ec)) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  json out = json::array();
  for (const auto& n : names) {
    out.push_back({{"name", n}, {"path", "rl_client/experiments/" + n + ".yaml"}});
  }
  return {{"configs", out}};
}

}  // namespace

void addApiRoutes(httplib::Server& s, WebApp& app) {
  s.Get("/api/health", guarded([&](const auto&, auto& res) {
          sendJson(res, {{"ok", true},
                         {"server", app.options.server},
                         {"server_up", app.sim.up()},
                         {"runs", app.runs.root().string()}});
        }));
  s.Get("/api/spec", guarded([&](const auto&, auto& res) { sendJson(res, app.sim.spec()); }));
  s.Get("/api/configs",
        guarded([&](const auto&, auto& res) { sendJson(res, configs(app.source_root)); }));
  s.Get("/api/runs", guarded([&](const auto&, auto& res) { sendJson(res, app.runs.list()); }));
  s.Get(R"(/api/runs/([^/]+))", guarded([&](const auto& req, auto& res) {
          sendJson(res, app.runs.detail(req.matches[1].str()));
        }));
  s.Get(R"(/api/runs/([^/]+)/files/(.+))", guarded([&](const auto& req, auto& res) {
          const fs::path f = app.runs.runFile(req.matches[1].str(), req.matches[2].str());
          res.set_content(nn::loadBytes(f.string()), contentType(f));
        }));
  s.Post("/api/try", guarded([&](const auto& req, auto& res) {
           sendJson(res, app.trials.run(jsonBody(req)));
         }));
}

}  // namespace reach::web
