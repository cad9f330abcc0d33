// reach-web's JSON API without a browser: reading runs, trying an agent on a target, live
// updates, starting and stopping runs, and every kind of bad request (a 4xx with a message,
// and the process keeps serving).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "web_test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace reach::web::test {
namespace {

void expectServing(WebFixture& f) { EXPECT_TRUE(f.get("/api/health")["ok"].get<bool>()); }

void expectError(const json& answer, const std::string& words) {
  ASSERT_TRUE(answer.contains("error")) << answer.dump();
  EXPECT_NE(answer["error"].get<std::string>().find(words), std::string::npos) << answer["error"];
}

TEST(WebApi, FinishedRunHasItsCurveAndEvaluationAndTheAgentActsOnAClickedTarget) {
  WebFixture f("finished");
  f.trainRun("short", 300);
  const json runs = f.get("/api/runs")["runs"];
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["name"], "short");
  EXPECT_EQ(runs[0]["state"], "finished");
  EXPECT_EQ(runs[0]["experiment"], "default");
  // Episodes end in waves of the vector env's size: a few more than asked for.
  const int episodes = runs[0]["checkpoint_episodes"];
  EXPECT_GE(episodes, 300);
  EXPECT_LT(episodes, 340);
  EXPECT_EQ(runs[0]["progress"]["episodes"], episodes);  // the final state, not the last report

  const json run = f.get("/api/runs/short");
  EXPECT_FALSE(run["metrics"].empty());
  EXPECT_EQ(run["metrics"].back()["episode"], 300.0);
  ASSERT_TRUE(run["eval"].is_object());
  EXPECT_EQ(run["eval"]["outcomes"].size(), 40u);
  EXPECT_TRUE(run["eval_markdown"].is_string());
  EXPECT_NE(run["config_yaml"].get<std::string>().find("name: default"), std::string::npos);
  EXPECT_EQ(f.http().Get("/api/runs/short/files/eval/eval_targets.png")->status, 200);

  const json t = f.post("/api/try", R"({"run": "short", "x": 0.3, "y": 0.1})", 200);
  EXPECT_NEAR(t["target"][0].get<double>(), 0.3, 1e-12);
  EXPECT_NEAR(t["target"][1].get<double>(), 0.1, 1e-12);
  double d2 = 0;
  for (int k = 0; k < 3; ++k)
    d2 += std::pow(t["achieved"][k].get<double>() - t["target"][k].get<double>(), 2);
  EXPECT_NEAR(t["distance"].get<double>(), std::sqrt(d2), 1e-6);
  const json frames = t["trajectory"]["frames"];
  ASSERT_GT(frames.size(), 3u);
  EXPECT_EQ(t["trajectory"]["rate_hz"], 60.0);
  EXPECT_EQ(frames.back()["ee"], t["achieved"]);  // the hand ends where the server says
  for (double q : frames.front()["q"]) EXPECT_NEAR(q, 0.0, 1e-9);  // from the initial pose
  EXPECT_EQ(t["camera_png"].get<std::string>().rfind("iVBORw0KGgo", 0), 0u);  // a PNG
  // The same target again: the same agent, the same simulation.
  EXPECT_EQ(f.post("/api/try", R"({"run": "short", "x": 0.3, "y": 0.1})", 200)["distance"],
            t["distance"]);
  const json policy =
      f.post("/api/try", R"({"run": "short", "x": 0.3, "y": 0.1, "refine": false})", 200);
  EXPECT_TRUE(policy["distance"].is_number());

  expectError(f.post("/api/try", R"({"run": "short", "x": 2.0, "y": 0.1})", 400), "off the table");
  expectError(f.post("/api/try", R"({"run": "short", "x": 0.02, "y": 0.4})", 400), "base");
  expectError(f.post("/api/try", R"({"run": "short", "x": "a", "y": 0.1})", 400), "'x'");
  expectServing(f);
}

TEST(WebApi, PathsOutsideTheRunsFolderAreRefused) {
  WebFixture f("paths");
  writeFile(f.runs() / "r" / "metrics.csv", "episode\n");
  const fs::path secret = f.runs().parent_path() / "reach_web_secret.txt";
  writeFile(secret, "secret");
  fs::create_symlink(secret, f.runs() / "r" / "leak.txt");
  fs::create_directory_symlink(f.runs().parent_path(), f.runs() / "linked");

  EXPECT_EQ(f.http().Get("/api/runs/r/files/metrics.csv")->body, "episode\n");
  expectError(f.get("/api/runs/r/files/leak.txt", 400), "outside the run folder");
  expectError(f.get("/api/runs/r/files/..%2F..%2Freach_web_secret.txt", 400), "without '..'");
  expectError(f.get("/api/runs/r/files/%2Fetc%2Fpasswd", 400), "relative");
  expectError(f.get("/api/runs/linked", 404), "no run");
  expectError(f.get("/api/runs/nope", 404), "no run 'nope'");
  expectError(f.get("/api/runs/..", 400), "not allowed");
  expectError(f.get("/api/runs/a%20b", 400), "not allowed");
  expectError(f.get("/api/runs/r/files/missing.png", 404), "has no file");
  // The symlinked folder is not listed either.
  const json runs = f.get("/api/runs")["runs"];
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["name"], "r");
  EXPECT_EQ(runs[0]["state"], "new");
  expectServing(f);
  fs::remove(secret);
}

TEST(WebApi, MalformedRequestsGetAMessageThatSaysWhatToFix) {
  WebFixture f("malformed");
  expectError(f.post("/api/try", "{not json", 400), "not valid JSON");
  expectError(f.post("/api/try", "[1, 2]", 400), "JSON object");
  expectError(f.post("/api/try", R"({"x": 0.3, "y": 0.1})", 400), "'run'");
  expectError(f.post("/api/try", R"({"run": "none", "x": 0.3, "y": 0.1})", 404), "no run");
  expectError(f.post("/api/runs", R"({"name": "x"})", 400), "'config'");
  expectError(f.post("/api/runs", R"({"config": "no_such_config"})", 404), "no experiment config");
  expectError(f.post("/api/runs", R"({"config": "../secret"})", 400), "'config'");
  expectError(
      f.post("/api/runs", R"({"config": "default", "overrides": ["hyperparameters.nope=1"]})", 422),
      "does not parse");
  expectError(f.post("/api/runs", R"({"config": "default", "overrides": "seed=1"})", 400),
              "list of strings");
  expectError(f.post("/api/runs", R"({"config": "default", "episodes": -3})", 400),
              "positive integer");
  expectError(f.post("/api/runs", R"({"config": "default", "name": "../x"})", 400), "not allowed");
  expectError(f.post("/api/runs/none/stop", "", 404), "no run");
  expectError(f.get("/api/nothing-here", 404), "no such page");
  expectError(f.post("/api/try", std::string(2 << 20, ' '), 413), "");
  expectServing(f);
}

TEST(WebApi, LiveUpdatesArriveWithinASecondOfTheTrainerWritingThem) {
  WebFixture f("live");
  const fs::path run = f.runs() / "live";
  writeFile(run / "metrics.csv", "episode,rolling_success\n100,0.5\n");
  writeFile(run / "status.json",
            R"({"state": "finished", "pid": 1, "experiment": "default", "episodes": 100,
                "total_episodes": 200, "threshold": 0.1, "rolling_success": 0.5,
                "rolling_distance": 0.05, "stage": 0, "stages": 1, "episodes_per_s": 10,
                "wall_time_s": 1})");
  std::mutex mu;
  std::string received;
  std::atomic<bool> stop{false};
  httplib::Client sse("127.0.0.1", f.port());
  std::thread reader([&] {
    sse.Get("/api/runs/live/events", [&](const char* data, std::size_t n) {
      std::lock_guard lock(mu);
      received.append(data, n);
      return !stop.load();
    });
  });
  const auto waitFor = [&](const std::string& text) {
    const auto t0 = Clock::now();
    while (Clock::now() - t0 < std::chrono::seconds(5)) {
      {
        std::lock_guard lock(mu);
        if (received.find(text) != std::string::npos) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  EXPECT_LT(waitFor("\"rolling_success\":0.5"), 1.0);  // the whole curve at once
  std::ofstream(run / "metrics.csv", std::ios::app) << "200,0.75\n";
  EXPECT_LT(waitFor("\"rolling_success\":0.75"), 1.0);
  std::string status = readFile(run / "status.json");
  status.replace(status.find("\"episodes\": 100"), 15, "\"episodes\": 150");
  writeFile(run / "status.json", status);
  EXPECT_LT(waitFor("\"episodes\":150"), 1.0);
  writeFile(run / "web.log", "hello from the trainer\n");
  EXPECT_LT(waitFor("hello from the trainer"), 1.0);
  stop = true;
  writeFile(run / "web.log", "hello from the trainer\nbye\n");  // wakes the reader to stop
  reader.join();
  std::lock_guard lock(mu);
  EXPECT_NE(received.find("event: progress"), std::string::npos);
  EXPECT_NE(received.find("event: metrics"), std::string::npos);
  EXPECT_NE(received.find("event: log"), std::string::npos);
}

// The run's object once it is in `state` with progress reported (within 120 s).
json waitForState(WebFixture& f, const std::string& run, const std::string& state) {
  const auto t0 = Clock::now();
  json r;
  while (Clock::now() - t0 < std::chrono::seconds(120)) {
    r = f.get("/api/runs/" + run);
    if (r["state"] == state && !r["progress"].is_null() && r["progress"]["episodes"] > 0) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ADD_FAILURE() << "no state " << state << ": " << r.dump();
  return r;
}

TEST(WebApi, StartsAStopsAndResumesATrainingRun) {
  WebFixture f("control");
  EXPECT_EQ(f.post("/api/runs", R"({"config": "default", "name": "web", "episodes": 20000})",
                   201)["name"],
            "web");
  const auto waitState = [&](const std::string& state) { return waitForState(f, "web", state); };
  const json running = waitState("running");
  EXPECT_TRUE(running["pid"].is_number());
  expectError(f.post("/api/runs", R"({"config": "default", "name": "web"})", 409), "running");
  expectError(f.post("/api/runs/web/resume", "", 409), "running");
  f.post("/api/runs/web/stop", "", 202);
  const json stopped = waitState("interrupted");
  EXPECT_FALSE(stopped["checkpoint_episodes"].is_null());
  EXPECT_NE(f.get("/api/runs/web")["log"].get<std::string>().find("interrupted"),
            std::string::npos);
  expectError(f.post("/api/runs/web/stop", "", 409), "not running");
  f.post("/api/runs/web/resume", "", 202);
  waitState("running");
  f.post("/api/runs/web/stop", "", 202);
  waitState("interrupted");
}

// A page of the server itself, as a browser sends its POSTs: Origin and Sec-Fetch-Site.
TEST(WebCrossSite, TheServersOwnPageStillStartsAndStopsARun) {
  WebFixture f("own_origin");
  const std::string own = "http://127.0.0.1:" + std::to_string(f.port());
  const httplib::Headers page{{"Origin", own}, {"Sec-Fetch-Site", "same-origin"}};
  const auto start =
      f.http().Post("/api/runs", page, R"({"config": "default", "name": "own", "episodes": 20000})",
                    "application/json; charset=utf-8");
  ASSERT_TRUE(start);
  EXPECT_EQ(start->status, 201) << start->body;
  waitForState(f, "own", "running");
  // stop as api.js sends it: no body, no Content-Type (fetch sends Content-Length: 0).
  const auto stop = f.http().Post("/api/runs/own/stop", page, "", "");
  ASSERT_TRUE(stop);
  EXPECT_EQ(stop->status, 202) << stop->body;
  waitForState(f, "own", "interrupted");
  // Without Origin (curl, scripts, these tests): the route answers.
  expectError(f.post("/api/runs/own/stop", "", 409), "not running");
}

}  // namespace
}  // namespace reach::web::test

namespace reach::web::test {
namespace {

WebOptions loopbackOptions(const fs::path& runs) {
  WebOptions o;
  o.listen = "127.0.0.1:0";
  o.runs_dir = runs.string();
  o.server = "127.0.0.1:1";  // never called by these requests
  o.source_root = REACH_SOURCE_ROOT;
  return o;
}

// reach-web without a token, and a runs folder with one run, "r".
struct OpenWeb {
  explicit OpenWeb(const std::string& name) : runs(fs::temp_directory_path() / name) {
    fs::remove_all(runs);
    fs::create_directories(runs / "r");
    WebOptions o = loopbackOptions(runs);
    o.reach_agent = REACH_AGENT_BIN;  // a request that got through would start it
    web = WebServer::start(o);
    http = std::make_unique<httplib::Client>("127.0.0.1", web->port());
  }
  // The error of a POST, which must have the status.
  std::string refused(const std::string& path, const httplib::Headers& headers,
                      const std::string& body, const std::string& type, int status) {
    const auto res = http->Post(path.c_str(), headers, body, type.c_str());
    if (!res) return "(no answer)";
    EXPECT_EQ(res->status, status) << path << ": " << res->body;
    return json::parse(res->body).value("error", "(no error)");
  }
  bool startedNothing() {
    return fs::exists(runs / "r") && !fs::exists(runs / "evil") &&
           std::distance(fs::directory_iterator(runs), fs::directory_iterator()) == 1 &&
           fs::is_empty(runs / "r");
  }
  fs::path runs;
  std::unique_ptr<WebServer> web;
  std::unique_ptr<httplib::Client> http;
};

void expectHas(const std::string& message, const std::string& words) {
  EXPECT_NE(message.find(words), std::string::npos) << message;
}

const char* const kStartEvil = R"({"config": "default", "name": "evil", "episodes": 100})";

TEST(WebCrossSite, APostFromAnotherSitesPageIsRefusedAndStartsNothing) {
  OpenWeb w("reach_web_foreign_origin");
  const std::string own = "127.0.0.1:" + std::to_string(w.web->port());
  for (const std::string& origin : std::vector<std::string>{
           "http://evil.example", "null", "http://127.0.0.1:1", "http://" + own + ".evil.example",
           "http://evil.example/" + own, "http://user@" + own}) {
    const std::string e =
        w.refused("/api/runs", {{"Origin", origin}}, kStartEvil, "application/json", 403);
    expectHas(e, "Origin '" + origin + "' is not this server's own");
    expectHas(e, "only from reach-web's own page, or from a client that sends no Origin");
  }
  // Body-less, as a form or a no-cors fetch to stop a run would be.
  expectHas(w.refused("/api/runs/r/stop", {{"Origin", "null"}}, "", "", 403), "Origin 'null'");
  expectHas(w.refused("/api/runs/r/stop", {{"Origin", "http://evil.example"}}, "",
                      "application/x-www-form-urlencoded", 403),
            "is not this server's own");
  // Two Origin headers, one of them right, are not the server's own either.
  expectHas(w.refused("/api/runs", {{"Origin", "http://" + own}, {"Origin", "http://evil.example"}},
                      kStartEvil, "application/json", 403),
            "is not this server's own");
  const std::string fetch_site = w.refused("/api/runs", {{"Sec-Fetch-Site", "cross-site"}},
                                           kStartEvil, "application/json", 403);
  expectHas(fetch_site, "Sec-Fetch-Site: cross-site");
  expectHas(fetch_site, "use reach-web's own page");
  const auto put =
      w.http->Put("/api/runs", {{"Origin", "http://evil.example"}}, kStartEvil, "application/json");
  ASSERT_TRUE(put);
  EXPECT_EQ(put->status, 403);
  EXPECT_TRUE(w.startedNothing());
  // Reading stays open to any page, as before.
  const auto health = w.http->Get(
      "/api/health", {{"Origin", "http://evil.example"}, {"Sec-Fetch-Site", "cross-site"}});
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200) << health->body;
  const auto runs = w.http->Get("/api/runs", {{"Origin", "null"}});
  ASSERT_TRUE(runs);
  EXPECT_EQ(runs->status, 200) << runs->body;
  EXPECT_EQ(json::parse(runs->body)["runs"].size(), 1u);
}

TEST(WebCrossSite, ABodyMustBeDeclaredJson) {
  OpenWeb w("reach_web_content_type");
  // What a page may send another site without a preflight: text/plain, a form.
  const std::string plain = w.refused("/api/runs", {}, kStartEvil, "text/plain", 415);
  expectHas(plain, "send Content-Type: application/json");
  expectHas(plain, "not 'text/plain'");
  expectHas(w.refused("/api/runs", {}, "config=default", "application/x-www-form-urlencoded", 415),
            "send Content-Type: application/json");
  expectHas(w.refused("/api/runs/r/stop", {}, "", "text/plain", 415), "not 'text/plain'");
  expectHas(w.refused("/api/try", {}, "--x--", "multipart/form-data; boundary=x", 415),
            "not 'multipart/form-data");
  EXPECT_TRUE(w.startedNothing());
  // JSON in any case, with a charset, and without Origin: the route answers.
  const std::string own = "http://127.0.0.1:" + std::to_string(w.web->port());
  expectHas(w.refused("/api/runs", {}, R"({"config": "no_such_config"})",
                      "Application/JSON; charset=utf-8", 404),
            "no experiment config");
  expectHas(w.refused("/api/runs", {{"Origin", own}}, R"({"config": "no_such_config"})",
                      "application/json", 404),
            "no experiment config");
  expectHas(w.refused("/api/runs/none/stop", {}, "", "", 404), "no run");
}

// DNS rebinding: evil.example made to resolve to 127.0.0.1 is same-origin with reach-web, so
// its Origin matches the Host; the Host is what gives it away, for a GET as for a POST.
TEST(WebCrossSite, OnLoopbackARequestNamingAnotherHostIsRefusedEvenAGet) {
  OpenWeb w("reach_web_foreign_host");
  const std::string port = std::to_string(w.web->port());
  for (const std::string& host : std::vector<std::string>{
           "evil.example:" + port, "evil.example", "127.0.0.1.evil.example:" + port,
           "localhost.evil.example:" + port, "127.0.0.1:" + port + "@evil.example", "::1", ""}) {
    const httplib::Headers page{{"Host", host}, {"Origin", "http://" + host}};
    for (const char* path : {"/api/runs", "/api/health", "/", "/static/app.js"}) {
      const auto res = w.http->Get(path, page);
      ASSERT_TRUE(res);
      EXPECT_EQ(res->status, 403) << host << path;
      const std::string e = json::parse(res->body).value("error", "(no error)");
      expectHas(e, "Host '" + host + "' is not a loopback name");
      expectHas(e, "answers only to loopback names");
      expectHas(e, "--listen on that address, --allow-remote and --token-file");
    }
    expectHas(w.refused("/api/runs", page, kStartEvil, "application/json", 403),
              "is not a loopback name");
    expectHas(w.refused("/api/runs/r/stop", page, "", "", 403), "is not a loopback name");
  }
  const auto twice =
      w.http->Get("/api/runs", {{"Host", "127.0.0.1:" + port}, {"Host", "evil.example:" + port}});
  ASSERT_TRUE(twice);
  EXPECT_EQ(twice->status, 403) << twice->body;
  EXPECT_TRUE(w.startedNothing());
}

TEST(WebCrossSite, OnLoopbackEveryLoopbackNameWithOrWithoutAPortIsServed) {
  OpenWeb w("reach_web_loopback_hosts");
  const std::string port = std::to_string(w.web->port());
  for (const std::string name :
       {"localhost", "127.0.0.1", "[::1]", "127.3.2.1", "app.localhost", "LocalHost"}) {
    for (const std::string& host : {name + ":" + port, name}) {
      const auto runs = w.http->Get("/api/runs", {{"Host", host}});
      ASSERT_TRUE(runs);
      EXPECT_EQ(runs->status, 200) << host << ": " << runs->body;
      // The page's own POST (its Origin is the Host) reaches the route.
      expectHas(w.refused("/api/runs", {{"Host", host}, {"Origin", "http://" + host}},
                          R"({"config": "no_such_config"})", "application/json", 404),
                "no experiment config");
    }
  }
}

// Listening on the network needs a token, and a name other than loopback is then expected.
TEST(WebSecurity, OffLoopbackTheHostIsNotChecked) {
  const fs::path runs = fs::temp_directory_path() / "reach_web_remote_host";
  fs::remove_all(runs);
  writeFile(runs / "token", "0123456789abcdef0123456789abcdef\n");
  WebOptions o = loopbackOptions(runs);
  o.listen = "0.0.0.0:0";
  o.allow_remote = o.insecure = true;
  o.token_file = (runs / "token").string();
  auto web = WebServer::start(o);
  httplib::Client c("127.0.0.1", web->port());
  const httplib::Headers remote{{"Host", "reach.example:" + std::to_string(web->port())},
                                {"Authorization", "Bearer 0123456789abcdef0123456789abcdef"}};
  const auto res = c.Get("/api/runs", remote);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(c.Get("/api/runs", {{"Host", "reach.example"}})->status, 401);
}

TEST(WebSecurity, OnlyLoopbackUnlessAllowedAndThenOnlyWithATokenAndTls) {
  const fs::path runs = fs::temp_directory_path() / "reach_web_security";
  const auto refused = [&](WebOptions o, const std::string& words) {
    try {
      WebServer::start(o);
      ADD_FAILURE() << "started on " << o.listen;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  WebOptions o = loopbackOptions(runs);
  o.listen = "0.0.0.0:0";
  refused(o, "pass --allow-remote");
  o.allow_remote = true;
  refused(o, "needs --token-file");
  const fs::path token = runs / "token";
  writeFile(token, "0123456789abcdef0123456789abcdef\n");
  o.token_file = token.string();
  refused(o, "without TLS");
}

TEST(WebSecurity, ATokenIsNeededForEveryRequestAndTheLinkSetsTheCookie) {
  const fs::path runs = fs::temp_directory_path() / "reach_web_token";
  fs::remove_all(runs);
  writeFile(runs / "token", "0123456789abcdef0123456789abcdef\n");
  WebOptions o = loopbackOptions(runs);
  o.token_file = (runs / "token").string();
  auto web = WebServer::start(o);
  httplib::Client c("127.0.0.1", web->port());
  EXPECT_EQ(c.Get("/api/runs")->status, 401);
  EXPECT_NE(c.Get("/api/runs")->body.find("token is required"), std::string::npos);
  EXPECT_EQ(c.Get("/api/runs", {{"Authorization", "Bearer wrong"}})->status, 401);
  EXPECT_EQ(
      c.Get("/api/runs", {{"Authorization", "Bearer 0123456789abcdef0123456789abcdef"}})->status,
      200);
  const auto link = c.Get("/?token=0123456789abcdef0123456789abcdef");
  EXPECT_EQ(link->status, 302);
  const std::string cookie = link->get_header_value("Set-Cookie");
  EXPECT_NE(cookie.find("HttpOnly"), std::string::npos);
  EXPECT_EQ(c.Get("/api/runs", {{"Cookie", cookie.substr(0, cookie.find(';'))}})->status, 200);
  EXPECT_EQ(c.Get("/static/app.js")->status, 401);  // the page's files too
  // On loopback, the link does not set the cookie for a page of another name.
  const auto rebound =
      c.Get("/?token=0123456789abcdef0123456789abcdef", {{"Host", "evil.example"}});
  EXPECT_EQ(rebound->status, 403);
  EXPECT_FALSE(rebound->has_header("Set-Cookie"));
}

}  // namespace
}  // namespace reach::web::test
