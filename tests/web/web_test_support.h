#pragma once
// What the reach-web tests share: a real reach-server, reach-web in this process on a free
// port over a scratch runs folder, an HTTP client for it, and short real training runs.
#include <httplib.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reach/web/web_server.h"
#include "server_process.h"

namespace reach::web::test {

class WebFixture {
 public:
  explicit WebFixture(const std::string& name);
  ~WebFixture();

  const std::filesystem::path& runs() const { return runs_; }
  const std::string& serverAddress() const { return server_->address(); }
  httplib::Client& http() { return *http_; }
  int port() const { return web_->port(); }
  nlohmann::json get(const std::string& path, int expect_status = 200);
  nlohmann::json post(const std::string& path, const std::string& body, int expect_status);

  // `reach-agent train --config default.yaml --episodes N` into runs()/name against the
  // fixture's server, to completion (with a short evaluation unless skip_eval).
  void trainRun(const std::string& name, int episodes, bool skip_eval = false);

 private:
  std::filesystem::path runs_;
  std::unique_ptr<testing::ServerProcess> server_;
  std::unique_ptr<WebServer> web_;
  std::unique_ptr<httplib::Client> http_;
};

std::string readFile(const std::filesystem::path& p);
void writeFile(const std::filesystem::path& p, const std::string& text);

}  // namespace reach::web::test
