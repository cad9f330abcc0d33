// reach-web's request handling in process, without a socket: the input is one raw HTTP request
// (request line, headers, body) as a client would send it, so that cpp-httplib's own parsing
// and routing (Server::process_request over a stream in memory) hand it to the routes of
// WebRoutes: the loopback Host check, the token check, the body limits, the JSON bodies, the
// override, name and path checks, the runs folder. An input whose first byte is 0x80 or above goes,
// without that byte, to a reach-web with a token. reach-server is a Unix socket that does not exist
// and reach-agent an executable that does not exist, so nothing leaves the process; run folders an
// input created are removed after it. Every request must be answered with an HTTP status line, and
// reach-web must still list its runs afterwards.
#include <fcntl.h>
#include <httplib.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "fuzz_target.h"
#include "reach/agent/checkpoint.h"
#include "reach/web/web_routes.h"

namespace fs = std::filesystem;

namespace {

// One request in, the answer out. Writes stop after a few (a stream that never ends would
// otherwise go on).
class MemoryStream : public httplib::Stream {
 public:
  explicit MemoryStream(std::string_view in) : in_(in) {}
  bool is_readable() const override { return true; }
  bool is_writable() const override { return out_.size() < (8 << 20); }
  ssize_t read(char* ptr, std::size_t size) override {
    const std::size_t n = std::min(size, in_.size() - at_);
    std::memcpy(ptr, in_.data() + at_, n);
    at_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, std::size_t size) override {
    if (!is_writable()) return -1;
    out_.append(ptr, size);
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 40000;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 8080;
  }
  socket_t socket() const override { return INVALID_SOCKET; }
  const std::string& output() const { return out_; }

 private:
  std::string_view in_;
  std::size_t at_ = 0;
  std::string out_;
};

// An httplib::Server that is handed requests instead of accepting connections.
class InProcessServer : public httplib::Server {
 public:
  InProcessServer() {
    // Content providers write only while the server "listens" (svr_sock_ valid).
    svr_sock_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    // Live updates stream until the page leaves: here it leaves after their first round.
    set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
      if (!res.content_provider_) return;
      res.content_provider_ = [inner = std::move(res.content_provider_), calls = 0](
                                  std::size_t offset, std::size_t length,
                                  httplib::DataSink& sink) mutable {
        return calls++ == 0 && inner(offset, length, sink);
      };
    });
  }
  std::string handle(std::string_view request) {
    MemoryStream strm(request);
    bool closed = false;
    process_request(strm, true, closed, nullptr);
    return strm.output();
  }
};

const char* const kToken = "0123456789abcdef0123456789abcdef";

struct Fixture {
  fs::path runs = reach::fuzz::scratchDir() / "runs";
  std::set<std::string> fixture_runs{"r", "bare"};
  std::unique_ptr<reach::web::WebRoutes> open_routes, token_routes;
  InProcessServer open, secured;

  Fixture() {
    writeRun(runs / "r");
    fs::create_directories(runs / "bare");
    reach::web::WebOptions o;
    o.runs_dir = runs.string();
    o.server = "unix:" + (reach::fuzz::scratchDir() / "no-reach-server.sock").string();
    o.source_root = fs::path(__FILE__).parent_path().parent_path().string();
    o.reach_agent = (reach::fuzz::scratchDir() / "no-reach-agent").string();
    open_routes = std::make_unique<reach::web::WebRoutes>(o);
    token_routes = std::make_unique<reach::web::WebRoutes>(o);
    open_routes->install(open, "");
    token_routes->install(secured, kToken);
  }

  static void write(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
  }

  // A finished run with a small checkpoint, its curve, log and evaluation.
  static void writeRun(const fs::path& dir) {
    write(dir / "status.json",
          R"({"state": "finished", "pid": 1, "experiment": "default", "algorithm": "SAC",
              "episodes": 100, "total_episodes": 100, "threshold": 0.1,
              "rolling_success": 0.5, "rolling_distance": 0.05, "stage": 0, "stages": 1,
              "episodes_per_s": 10, "wall_time_s": 1})");
    write(dir / "metrics.csv", "episode,rolling_success\n100,0.5\n");
    write(dir / "web.log", "$ reach-agent train\n");
    write(dir / "eval" / "eval.json", R"({"episodes": 1, "outcomes": []})");
    write(dir / "eval" / "eval.md", "| algorithm |\n");
    reach::agent::CheckpointDir((dir / "checkpoint").string())
        .write(
            100, 0, [](const std::string& path) { write(path, "agent"); }, "state",
            "name: default\n");
  }

  // Run folders an input created go; the fixture's log is kept short.
  void tidy() {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(runs, ec)) {
      if (!fixture_runs.contains(e.path().filename().string())) fs::remove_all(e.path(), ec);
    }
    if (fs::file_size(runs / "r" / "web.log", ec) > (1 << 20))
      write(runs / "r" / "web.log", "$ reach-agent train\n");
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture f;
  std::string_view request = reach::fuzz::bytesOf(data, size);
  const bool with_token = !request.empty() && static_cast<unsigned char>(request[0]) >= 0x80;
  if (with_token) request.remove_prefix(1);
  if (request.empty()) return 0;
  const std::string answer = (with_token ? f.secured : f.open).handle(request);
  if (!answer.starts_with("HTTP/1.1 ")) {
    std::fprintf(stderr, "no HTTP answer: %.200s\n", answer.c_str());
    std::abort();
  }
  f.tidy();
  const std::string runs = f.open.handle("GET /api/runs HTTP/1.1\r\nHost: 127.0.0.1:8080\r\n\r\n");
  if (!runs.starts_with("HTTP/1.1 200 ")) {
    std::fprintf(stderr, "GET /api/runs after the input: %.300s\n", runs.c_str());
    std::abort();
  }
  return 0;
}
