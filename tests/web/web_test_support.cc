#include "web_test_support.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "reach/common/child_process.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace reach::web::test {

WebFixture::WebFixture(const std::string& name) {
  runs_ = fs::temp_directory_path() / ("reach_web_" + name);
  fs::remove_all(runs_);
  fs::create_directories(runs_);
  server_ = std::make_unique<testing::ServerProcess>(
      std::vector<std::string>{"--threads", "2", "--max-sessions", "64"});
  WebOptions o;
  o.listen = "127.0.0.1:0";
  o.runs_dir = runs_.string();
  o.server = server_->address();
  o.source_root = REACH_SOURCE_ROOT;
  o.reach_agent = REACH_AGENT_BIN;
  web_ = WebServer::start(o);
  http_ = std::make_unique<httplib::Client>("127.0.0.1", web_->port());
  http_->set_read_timeout(120, 0);
}

WebFixture::~WebFixture() {
  web_.reset();
  server_.reset();
}

json WebFixture::get(const std::string& path, int expect_status) {
  const auto res = http_->Get(path.c_str());
  if (!res) throw std::runtime_error("GET " + path + ": no answer");
  EXPECT_EQ(res->status, expect_status) << "GET " << path << ": " << res->body;
  return json::parse(res->body);
}

json WebFixture::post(const std::string& path, const std::string& body, int expect_status) {
  const auto res = http_->Post(path.c_str(), body, "application/json");
  if (!res) throw std::runtime_error("POST " + path + ": no answer");
  EXPECT_EQ(res->status, expect_status) << "POST " << path << ": " << res->body;
  return json::parse(res->body);
}

void WebFixture::trainRun(const std::string& name, int episodes, bool skip_eval) {
  std::vector<std::string> args{
      "train",
      "--config",
      std::string(REACH_SOURCE_ROOT) + "/rl_client/experiments/default.yaml",
      "--out",
      (runs_ / name).string(),
      "--server",
      server_->address(),
      "--episodes",
      std::to_string(episodes),
      "--set",
      "evaluation.episodes=40"};
  if (skip_eval) args.push_back("--skip-eval");
  ChildProcess::Options o;
  o.capture_stderr = true;
  auto p = ChildProcess::start(REACH_AGENT_BIN, args, std::move(o));
  const auto status = p->wait(std::chrono::seconds(240));
  std::string out;
  for (const auto& l : p->output()) out += l + "\n";
  ASSERT_EQ(status, std::optional<int>(0)) << out;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeFile(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

}  // namespace reach::web::test
