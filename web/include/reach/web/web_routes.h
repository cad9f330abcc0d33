#pragma once
// reach-web's request handling on an httplib::Server: the page's files, the JSON API, live
// updates, the body limits and the token check. WebServer serves it on a socket; the fuzz
// target (fuzz/web_routes_fuzz.cc) hands it requests in process.
#include <httplib.h>

#include <memory>
#include <string>

#include "reach/web/web_server.h"

namespace reach::web {

struct WebApp;

class WebRoutes {
 public:
  // The runs folder, the reach-server client and the trainer processes of the options.
  explicit WebRoutes(const WebOptions& options);
  ~WebRoutes();
  // Every route onto s; with a token, every request must carry it, and when the options'
  // --listen is loopback, a loopback Host. Throws std::runtime_error when the page's files
  // are missing.
  void install(httplib::Server& s, const std::string& token);

 private:
  std::unique_ptr<WebApp> app_;
};

}  // namespace reach::web
