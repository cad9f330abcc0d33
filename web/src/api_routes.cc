// The reading routes of web/API.md and POST /api/try.
#include "reach/common/version.h"
#include "reach/nn/binary_io.h"
#include "reach/web/request_checks.h"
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
  // The runs folder by its name only: where it lies on this machine is none of a page's
  // business.
  s.Get("/api/health", guarded([&](const auto&, auto& res) {
          sendJson(res, {{"ok", true},
                         {"version", kVersion},
                         {"server", app.options.server},
                         {"server_up", app.sim.up()},
                         {"runs", app.runs.root().filename().string()}});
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
  s.Post("/api/try", withBody([&](const auto&, const std::string& body, auto& res) {
           sendJson(res, app.trials.run(parseJsonObject(body)));
         }));
}

}  // namespace reach::web
