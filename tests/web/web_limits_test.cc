// reach-web against requests built to hurt it: bodies over 1 MiB however they are sent
// (chunked, compressed), override keys nested 200000 deep, bodies made to cost CPU, the
// health answer, and twenty viewers of a run with a large checkpoint. reach-web runs as a
// process of its own (REACH_WEB_BIN; $REACH_WEB_UNDER_TEST tries another build), so that its
// CPU time can be read from /proc and a crash is seen as one. No reach-server: none of these
// requests gets that far.
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "reach/agent/checkpoint.h"
#include "reach/common/child_process.h"
#include "reach/common/version.h"

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace reach::web::test {
namespace {

// The CPU bounds are for an optimised build; a sanitized or unoptimised reach-web gets more.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || !defined(__OPTIMIZE__)
#define REACH_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define REACH_SANITIZED 1
#endif
#endif
#ifdef REACH_SANITIZED
constexpr double kSlowdown = 4.0;
#else
constexpr double kSlowdown = 1.0;
#endif

void writeAtomically(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  const fs::path tmp = p.string() + ".tmp";
  std::ofstream(tmp, std::ios::binary) << text;
  fs::rename(tmp, p);
}

class WebProcess {
 public:
  explicit WebProcess(const std::string& name) {
    // reach-web closes a connection whose body it did not read while the client still sends.
    std::signal(SIGPIPE, SIG_IGN);
    runs_ = fs::temp_directory_path() / ("reach_web_limits_" + name);
    fs::remove_all(runs_);
    fs::create_directories(runs_);
    const char* other = std::getenv("REACH_WEB_UNDER_TEST");
    ChildProcess::Options o;
    o.capture_stderr = true;
    process_ = ChildProcess::start(
        other ? other : REACH_WEB_BIN,
        {"--listen", "127.0.0.1:0", "--runs", runs_.string(), "--server", "127.0.0.1:1",
         "--source-root", REACH_SOURCE_ROOT, "--reach-agent", "/nonexistent/reach-agent"},
        std::move(o));
    const auto line = process_->waitForLine("reach-web: serving ", std::chrono::seconds(30));
    if (!line) throw std::runtime_error("reach-web did not start");
    const auto colon = line->find(':', line->find("//"));
    http_ = std::make_unique<httplib::Client>("127.0.0.1", std::stoi(line->substr(colon + 1)));
    http_->set_read_timeout(60, 0);
    port_ = std::stoi(line->substr(colon + 1));
  }
  ~WebProcess() { process_->terminate(std::chrono::seconds(5)); }

  httplib::Client& http() { return *http_; }
  int port() const { return port_; }
  const fs::path& runs() const { return runs_; }
  bool running() { return process_->running(); }
  // User and system CPU time of every thread of reach-web so far.
  double cpuMs() const {
    std::ifstream in("/proc/" + std::to_string(process_->pid()) + "/stat");
    std::string text((std::istreambuf_iterator<char>(in)), {});
    std::istringstream fields(text.substr(text.rfind(')') + 2));
    std::string f;
    double ticks = 0;
    for (int i = 3; i <= 15 && fields >> f; ++i) {
      if (i >= 14) ticks += std::stod(f);  // utime, stime
    }
    return ticks * 1000.0 / static_cast<double>(::sysconf(_SC_CLK_TCK));
  }

 private:
  fs::path runs_;
  std::unique_ptr<ChildProcess> process_;
  std::unique_ptr<httplib::Client> http_;
  int port_ = 0;
};

// The body in 64 KiB chunks (Transfer-Encoding: chunked: no Content-Length to refuse it by).
httplib::Result postChunked(httplib::Client& c, const std::string& path, const std::string& body) {
  return c.Post(
      path.c_str(),
      [&body](std::size_t offset, httplib::DataSink& sink) {
        const std::size_t n = std::min<std::size_t>(1 << 16, body.size() - offset);
        if (n > 0) sink.write(body.data() + offset, n);
        if (offset + n >= body.size()) sink.done();
        return true;
      },
      "application/json");
}

std::string errorOf(const httplib::Result& res) {
  if (!res) return "(no answer: " + httplib::to_string(res.error()) + ")";
  const json j = json::parse(res->body, nullptr, false);
  return j.is_object() && j.contains("error") ? j["error"].get<std::string>()
                                              : "(not a JSON error)";
}

// {"run": "r", "x": 0.3, "y": 0.1, "config": "default", "pad": "xxx..."}: valid for every route.
std::string paddedBody(std::size_t bytes) {
  return json{
      {"run", "r"}, {"x", 0.3}, {"y", 0.1}, {"config", "default"}, {"pad", std::string(bytes, 'x')}}
      .dump();
}

std::string nestedKey(int levels) {
  std::string key = "a";
  key.reserve(2 * static_cast<std::size_t>(levels));
  for (int i = 1; i < levels; ++i) key += ".a";
  return key + "=1";
}

std::string startBody(const std::vector<std::string>& overrides) {
  return json{{"config", "default"}, {"name", "limits"}, {"overrides", overrides}}.dump();
}

const std::vector<std::string> kBodyRoutes = {"/api/try",           "/api/runs",
                                              "/api/runs/r/eval",   "/api/runs/r/stop",
                                              "/api/runs/r/resume", "/api/no-such-route"};

TEST(WebLimits, ChunkedAndCompressedBodiesOverOneMebibyteAreRefusedOnEveryRoute) {
  WebProcess web("chunked");
  fs::create_directories(web.runs() / "r");
  const std::string big = paddedBody(10 << 20);
  for (const auto& route : kBodyRoutes) {
    const auto res = postChunked(web.http(), route, big);
    ASSERT_TRUE(res) << route << ": " << errorOf(res);
    EXPECT_EQ(res->status, 413) << route << ": " << res->body.substr(0, 200);
    EXPECT_NE(errorOf(res).find("larger than 1 MiB"), std::string::npos) << route;
  }
  // Compressed to a few KiB (under any Content-Length limit), 10 MiB once inflated.
  httplib::Client gz("127.0.0.1", web.port());
  gz.set_compress(true);
  for (const auto& route : kBodyRoutes) {
    const auto res = gz.Post(route.c_str(), big, "application/json");
    ASSERT_TRUE(res) << route << ": " << errorOf(res);
    EXPECT_EQ(res->status, 413) << route << ": " << res->body.substr(0, 200);
  }
  // With a Content-Length, as before.
  EXPECT_EQ(web.http().Post("/api/try", big, "application/json")->status, 413);
  // A small chunked body is read as any other.
  const auto small = postChunked(web.http(), "/api/runs", R"({"config": "no_such_config"})");
  ASSERT_TRUE(small);
  EXPECT_EQ(small->status, 404);
  EXPECT_NE(errorOf(small).find("no experiment config"), std::string::npos);
  // Methods without routes are refused before their body is read.
  const auto put = web.http().Put("/api/runs", std::string(2 << 20, ' '), "application/json");
  if (put) {
    EXPECT_EQ(put->status, 404);
  }
  EXPECT_TRUE(web.running());
  EXPECT_EQ(web.http().Get("/api/health")->status, 200);
}

TEST(WebLimits, OverridesAreCheckedAndBoundedBeforeTheConfigParserSeesThem) {
  WebProcess web("overrides");
  const auto refused = [&](const std::vector<std::string>& overrides, const std::string& words) {
    const auto res = web.http().Post("/api/runs", startBody(overrides), "application/json");
    ASSERT_TRUE(res) << words << ": reach-web did not answer";
    EXPECT_EQ(res->status, 400) << res->body.substr(0, 300);
    EXPECT_NE(errorOf(res).find(words), std::string::npos) << errorOf(res);
  };
  // 391 KB: it ended reach-web by SIGSEGV. Now too large a JSON body, and within that size a
  // key is refused by its depth.
  const auto t0 = Clock::now();
  const auto huge =
      web.http().Post("/api/runs", startBody({nestedKey(200000)}), "application/json");
  ASSERT_TRUE(huge);
  EXPECT_EQ(huge->status, 413);
  EXPECT_NE(errorOf(huge).find("at most 64 KiB"), std::string::npos) << errorOf(huge);
  refused({nestedKey(30000)}, "30000 dotted segments");
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 1.0);
  refused({nestedKey(9)}, "at most 8");
  refused({std::string(129, 'k') + "=1"}, "bytes long");
  refused({"seed=" + std::string(513, '1')}, "bytes long");
  refused({"seed=" + std::string(9, '[') + std::string(9, ']')}, "nests lists or maps");
  refused({"seed=&a [*a]"}, "anchors and aliases");
  refused({"seed=1\n  - 2"}, "one line");
  refused({"seed"}, "key=value");
  refused({"=1"}, "key=value");
  refused({"a..b=1"}, "dotted names");
  refused({"--out=/tmp=1"}, "dotted names");
  refused(std::vector<std::string>(33, "seed=1"), "at most 32");
  const auto name = web.http().Post(
      "/api/runs", json{{"config", "default"}, {"name", std::string(129, 'n')}}.dump(),
      "application/json");
  EXPECT_EQ(name->status, 400);
  // Within the bounds the config parser has the last word.
  const auto deep = web.http().Post(
      "/api/runs", startBody({"hyperparameters.a.b.c.d.e.f.g=1", "seed=[[[[[[[[1]]]]]]]]"}),
      "application/json");
  EXPECT_EQ(deep->status, 422) << deep->body;
  EXPECT_TRUE(web.running());
}

struct Attack {
  std::string what;
  std::function<httplib::Result(httplib::Client&)> send;
  bool bounded = true;  // false: spent in cpp-httplib before reach-web's code runs
};

// JSON bodies of about `bytes`, each built to cost: many keys, deep nesting, one long string.
std::string wideJson(std::size_t bytes) {
  std::string out = R"({"config": "default", "run": "r", "x": 0.3, "y": 0.1)";
  for (int i = 0; out.size() + 16 < bytes; ++i) out += ",\"k" + std::to_string(i) + "\":0";
  return out + "}";
}
std::string deepJson(std::size_t bytes) {
  const std::size_t n = (bytes - 64) / 2;
  return R"({"config": "default", "x": )" + std::string(n, '[') + std::string(n, ']') + "}";
}

std::vector<Attack> worstRequests() {
  const std::size_t mb = 1 << 20, json_max = 64 << 10;
  const auto post = [](std::string path, std::string body) {
    return
        [path, body](httplib::Client& c) { return c.Post(path.c_str(), body, "application/json"); };
  };
  std::vector<Attack> out;
  for (const std::string route :
       {"/api/runs", "/api/try", "/api/runs/r/eval", "/api/runs/r/stop", "/api/runs/r/resume"}) {
    out.push_back({"POST " + route + ": 1 MiB of JSON", post(route, paddedBody(mb - 128))});
    out.push_back({"POST " + route + ": 64 KiB string", post(route, paddedBody(json_max - 128))});
    out.push_back({"POST " + route + ": 64 KiB of keys", post(route, wideJson(json_max))});
    out.push_back({"POST " + route + ": 64 KiB nested", post(route, deepJson(json_max))});
  }
  // 32 overrides as large as the bounds allow; unknown keys, so the parser refuses them last.
  std::vector<std::string> largest;
  for (int i = 0; i < 32; ++i) {
    const std::string value = "[[[[[[[[" + std::string(480, '1') + "]]]]]]]]";
    largest.push_back("hyperparameters.k" + std::to_string(i) + ".b.c.d.e.f.g=" + value);
  }
  out.push_back(
      {"POST /api/runs: 32 overrides at the bounds", post("/api/runs", startBody(largest))});
  out.push_back({"POST /api/runs: a key nested 200000 deep (391 KB)",
                 post("/api/runs", startBody({nestedKey(200000)}))});
  out.push_back({"POST /api/runs: a key nested 30000 deep (59 KB)",
                 post("/api/runs", startBody({nestedKey(30000)}))});
  out.push_back({"POST /api/try: 1 MiB chunked", [b = paddedBody(mb - 128)](httplib::Client& c) {
                   return postChunked(c, "/api/try", b);
                 }});
  out.push_back({"POST /api/try: 64 MiB gzip-compressed (64 KiB sent)",
                 [b = paddedBody(64 * mb)](httplib::Client& c) {
                   c.set_compress(true);
                   auto res = c.Post("/api/try", b, "application/json");
                   c.set_compress(false);
                   return res;
                 }});
  const std::string files = "/api/runs/r/files/" + std::string(8000, '.');
  out.push_back({"GET /api/runs/r/files/<8000 dots>",
                 [files](httplib::Client& c) { return c.Get(files.c_str()); }});
  httplib::Headers many;
  for (int i = 0; i < 80000; ++i) many.emplace("X-" + std::to_string(i), "1");
  out.push_back({"GET /api/health with 1 MB of headers (80000)",
                 [many](httplib::Client& c) { return c.Get("/api/health", many); }, false});
  return out;
}

TEST(WebLimits, NoRequestOfAMebibyteTakesMoreThan50MsOfCpu) {
  WebProcess web("cpu");
  fs::create_directories(web.runs() / "r");
  constexpr int kRepeats = 5;  // /proc counts in 10 ms ticks
  for (const Attack& a : worstRequests()) {
    const double before = web.cpuMs();
    int status = 0;
    for (int i = 0; i < kRepeats; ++i) {
      const auto res = a.send(web.http());
      ASSERT_TRUE(res) << a.what << ": " << errorOf(res) << " (reach-web running: " << web.running()
                       << ")";
      status = res->status;
    }
    const double ms = (web.cpuMs() - before) / kRepeats;
    std::printf("reach-web CPU %6.1f ms  HTTP %d  %s\n", ms, status, a.what.c_str());
    if (a.bounded) {
      EXPECT_LE(ms, 50.0 * kSlowdown) << a.what;
    }
  }
  EXPECT_TRUE(web.running());
}

// A checkpoint of `bytes` (one agent file), as the trainer writes it, and a status.
void writeRun(const fs::path& dir, std::size_t bytes, std::int64_t episodes) {
  // RUN/checkpoint, as agent::checkpointDirOf says (trainer.h brings Eigen, which <resolv.h>
  // of httplib.h breaks with its macro _res).
  agent::CheckpointDir((dir / "checkpoint").string())
      .write(
          episodes, 0,
          [bytes](const std::string& path) {
            std::ofstream(path, std::ios::binary) << std::string(bytes, '\1');
          },
          "state", "name: default\n");
}

void writeStatus(const fs::path& dir, int episodes) {
  writeAtomically(dir / "status.json", json{{"state", "interrupted"},
                                            {"pid", 1},
                                            {"experiment", "default"},
                                            {"algorithm", "SAC"},
                                            {"episodes", episodes},
                                            {"total_episodes", 100000},
                                            {"threshold", 0.1},
                                            {"rolling_success", 0.5},
                                            {"rolling_distance", 0.05},
                                            {"stage", 0},
                                            {"stages", 1},
                                            {"episodes_per_s", 80},
                                            {"wall_time_s", 1}}
                                           .dump());
}

TEST(WebLimits, TwentyViewersOfARunWithALargeCheckpointCostLittle) {
  WebProcess web("viewers");
  const fs::path run = web.runs() / "big";
  writeRun(run, 64 << 20, 1000);
  writeStatus(run, 1000);
  // GET /api/runs no longer reads and checksums the checkpoint's 64 MB.
  ASSERT_EQ(json::parse(web.http().Get("/api/runs")->body)["runs"][0]["checkpoint_episodes"], 1000);
  double before = web.cpuMs();
  const auto t0 = Clock::now();
  for (int i = 0; i < 20; ++i) ASSERT_EQ(web.http().Get("/api/runs")->status, 200);
  const double list_wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  const double list_cpu_ms = web.cpuMs() - before;
  std::printf("20 x GET /api/runs: %.0f ms CPU, %.0f ms wall\n", list_cpu_ms, list_wall_ms);
  EXPECT_LT(list_cpu_ms, 100.0 * kSlowdown);

  // Twenty live-update viewers while the trainer reports 10 times a second.
  std::atomic<bool> stop{false};
  std::atomic<int> last_seen{0};
  std::vector<std::thread> viewers;
  for (int v = 0; v < 20; ++v) {
    viewers.emplace_back([&] {
      httplib::Client c("127.0.0.1", web.port());
      std::string buffer;
      c.Get("/api/runs/big/events", [&](const char* data, std::size_t n) {
        buffer.append(data, n);
        if (buffer.find("\"episodes\":1020") != std::string::npos) {
          ++last_seen;
          buffer.clear();
        } else if (buffer.size() > 4096) {
          buffer.erase(0, buffer.size() - 64);
        }
        return !stop.load();
      });
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // all connected
  before = web.cpuMs();
  for (int k = 1; k <= 20; ++k) {
    writeStatus(run, 1000 + k);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const auto wait0 = Clock::now();
  while (last_seen < 20 && Clock::now() - wait0 < std::chrono::seconds(10))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double watch_cpu_ms = web.cpuMs() - before;
  std::printf("20 viewers, 20 reports: %.0f ms CPU of reach-web (%d viewers saw the last)\n",
              watch_cpu_ms, last_seen.load());
  EXPECT_EQ(last_seen, 20);
  // 20 viewers x 20 reports: each viewer polls and gets one progress event per report.
  EXPECT_LT(watch_cpu_ms, 600.0 * kSlowdown);
  stop = true;
  writeStatus(run, 2000);  // an event wakes each viewer to see `stop`
  for (auto& t : viewers) t.join();
}

TEST(WebLimits, AStartThatFailedLeavesNothingForTheNextRequestToCrashOn) {
  WebProcess web("failed_start");  // its reach-agent does not exist
  const std::string body = R"({"config": "default", "name": "again"})";
  for (int i = 0; i < 2; ++i) {
    const auto res = web.http().Post("/api/runs", body, "application/json");
    ASSERT_TRUE(res) << "attempt " << i + 1 << ": " << errorOf(res);
    EXPECT_EQ(res->status, i == 0 ? 500 : 409) << res->body;
  }
  const auto resume = web.http().Post("/api/runs/again/resume", "", "application/json");
  ASSERT_TRUE(resume) << errorOf(resume);
  EXPECT_EQ(resume->status, 409);
  EXPECT_TRUE(web.running());
}

// Found by fuzz/web_routes_fuzz.cc: the 404 repeated the path, and JSON of invalid UTF-8
// threw out of httplib's error handling (std::terminate).
TEST(WebLimits, APathOfInvalidUtf8GetsAnAnswerNotACrash) {
  WebProcess web("utf8");
  for (const char* path : {"/%FF", "/api/runs/%FF", "/api/runs/r%E4/files/x"}) {
    const auto get = web.http().Get(path);
    ASSERT_TRUE(get) << path << ": " << errorOf(get);
    EXPECT_GE(get->status, 400) << path;
    EXPECT_TRUE(json::parse(get->body, nullptr, false).is_object()) << path << ": " << get->body;
  }
  const auto post = web.http().Post("/api/runs/bare/re%E4ume", "", "application/json");
  ASSERT_TRUE(post) << errorOf(post);
  EXPECT_EQ(post->status, 404);
  EXPECT_TRUE(web.running());
}

TEST(WebLimits, HealthHasTheVersionAndNotTheRunsFolderPath) {
  WebProcess web("health");
  const auto res = web.http().Get("/api/health");
  ASSERT_TRUE(res);
  const json h = json::parse(res->body);
  EXPECT_EQ(h["version"], kVersion);
  EXPECT_EQ(h["runs"], web.runs().filename().string());
  EXPECT_EQ(res->body.find(web.runs().parent_path().string() + "/"), std::string::npos)
      << res->body;
  // Nor do the messages of a missing run.
  const auto missing = web.http().Get("/api/runs/nope");
  EXPECT_EQ(missing->body.find(web.runs().parent_path().string() + "/"), std::string::npos)
      << missing->body;
}

}  // namespace
}  // namespace reach::web::test
