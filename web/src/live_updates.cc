// GET /api/runs/<name>/events: Server-Sent Events with a run's progress, new metrics rows and
// log output. One watcher per run, shared by all its viewers, looks at the run's files (a stat
// every kPoll), reads the Run object once when the status changed and wakes the viewers; each
// viewer sends that and reads the metrics and log rows that are new to it. A report reaches
// the page within about kPoll of the trainer writing it. (Each viewer polling and reading by
// itself woke 20 times a second: with 20 viewers that cost the trainer a sixth of its speed
// on two cores.)
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

#include "reach/agent/run_status.h"
#include "web_app.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace reach::web {
namespace {

constexpr auto kPoll = std::chrono::milliseconds(50);
constexpr auto kPing = std::chrono::seconds(15);
// A viewer with nothing new looks this often whether its page is still there.
constexpr auto kGoneCheck = std::chrono::seconds(1);

struct Watch {
  std::string run;
  fs::path dir;
  std::uint64_t seen = 0;         // the watcher's version this viewer has woken for
  std::uint64_t run_version = 0;  // the Run object this viewer sent last
  std::uintmax_t metrics_at = 0, log_at = 0;
  std::string state;
  bool first = true;
  std::chrono::steady_clock::time_point last_sent = std::chrono::steady_clock::now();
};

std::string eventText(const char* event, const json& data) {
  return std::string("event: ") + event + "\ndata: " + jsonText(data) + "\n\n";
}

bool send(httplib::DataSink& sink, const std::string& text) {
  return sink.write(text.data(), text.size());
}

bool send(httplib::DataSink& sink, const char* event, const json& data) {
  return send(sink, eventText(event, data));
}

fs::file_time_type mtime(const fs::path& p) {
  std::error_code ec;
  const auto t = fs::last_write_time(p, ec);
  return ec ? fs::file_time_type{} : t;
}

std::uintmax_t size(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : n;
}

// The files a viewer reads, as a watcher sees them.
struct Fingerprint {
  fs::file_time_type status_time{}, eval_time{};
  std::uintmax_t metrics_size = 0, log_size = 0;
  bool operator==(const Fingerprint&) const = default;
};

Fingerprint fingerprintOf(const fs::path& dir) {
  return {mtime(agent::runStatusPathOf(dir.string())), mtime(dir / "eval" / "eval.json"),
          size(dir / "metrics.csv"), size(dir / kWebLog)};
}

// The Run object as the events carry it, read once for all the viewers of a run.
struct RunEvents {
  std::uint64_t version = 0;  // bumped whenever it was read again
  std::string progress, state_change, state;
  bool vanished = false;  // the run folder went: the page reconnects and learns it
};

// Looks at one run's files every kPoll while it has viewers; a change bumps the version, and
// a new status or evaluation (reach-agent eval writes no status) the Run object's events.
class RunWatcher {
 public:
  RunWatcher(const RunsFolder& runs, std::string run, fs::path dir)
      : runs_(runs), run_(std::move(run)), dir_(std::move(dir)), last_(fingerprintOf(dir_)) {
    events_ = readEvents(0);
    thread_ = std::thread([this] { loop(); });
  }
  ~RunWatcher() {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  std::uint64_t version() {
    std::lock_guard lock(mu_);
    return version_;
  }
  std::shared_ptr<const RunEvents> events() {
    std::lock_guard lock(mu_);
    return events_;
  }
  // Until the version is past `seen` (then `seen` becomes it) or `timeout` passed.
  void waitForChange(std::uint64_t& seen, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mu_);
    cv_.wait_for(lock, timeout, [&] { return version_ != seen || stop_; });
    seen = version_;
  }

 private:
  std::shared_ptr<const RunEvents> readEvents(std::uint64_t version) const {
    auto e = std::make_shared<RunEvents>();
    e->version = version;
    try {
      const json run = runs_.run(run_);
      e->progress = eventText("progress", run);
      e->state_change = eventText("state", run);
      e->state = run["state"];
    } catch (const std::exception&) {
      e->vanished = true;
    }
    return e;
  }
  void loop() {
    std::unique_lock lock(mu_);
    while (!cv_.wait_for(lock, kPoll, [this] { return stop_; })) {
      lock.unlock();
      const Fingerprint now = fingerprintOf(dir_);
      const bool run_changed =
          now.status_time != last_.status_time || now.eval_time != last_.eval_time;
      auto events = run_changed ? readEvents(events_->version + 1) : nullptr;
      lock.lock();
      if (now == last_) continue;
      last_ = now;
      if (events) events_ = std::move(events);
      ++version_;
      cv_.notify_all();
    }
  }
  const RunsFolder& runs_;
  const std::string run_;
  const fs::path dir_;
  Fingerprint last_;  // the loop's own
  std::mutex mu_;
  std::condition_variable cv_;
  std::uint64_t version_ = 0;
  std::shared_ptr<const RunEvents> events_;
  bool stop_ = false;
  std::thread thread_;
};

// The watcher of a run, shared while viewers hold it; the last viewer to go ends it.
std::shared_ptr<RunWatcher> watcherOf(const RunsFolder& runs, const std::string& run,
                                      const fs::path& dir) {
  static std::mutex mu;
  static std::map<std::pair<const RunsFolder*, std::string>, std::weak_ptr<RunWatcher>> watchers;
  std::lock_guard lock(mu);
  std::erase_if(watchers, [](const auto& e) { return e.second.expired(); });
  auto& slot = watchers[{&runs, run}];
  auto w = slot.lock();
  if (!w) slot = w = std::make_shared<RunWatcher>(runs, run, dir);
  return w;
}

// What changed since the last call, as events; false once the page has gone.
bool poll(RunWatcher& watcher, Watch& w, httplib::DataSink& sink) {
  bool sent = false;
  const auto run = watcher.events();
  if (run->vanished) return false;
  if (w.first || run->version != w.run_version) {
    if (!send(sink, run->progress)) return false;
    if (!w.first && run->state != w.state && !send(sink, run->state_change)) return false;
    w.run_version = run->version;
    w.state = run->state;
    sent = true;
  }
  const fs::path csv = w.dir / "metrics.csv";
  const std::uintmax_t csv_size = size(csv);
  // At first the whole curve (rows may have arrived since the page read the run), and again
  // when a resumed run cut the file back to its checkpoint.
  if (w.first || csv_size < w.metrics_at) {
    w.metrics_at = 0;
    if (!send(sink, "metrics", {{"reset", true}, {"rows", readMetricsFrom(csv, w.metrics_at)}}))
      return false;
    sent = true;
  } else if (csv_size > w.metrics_at) {
    const json rows = readMetricsFrom(csv, w.metrics_at);
    if (!rows.empty() && !send(sink, "metrics", {{"rows", rows}})) return false;
    sent = sent || !rows.empty();
  }
  const fs::path log = w.dir / kWebLog;
  const std::uintmax_t log_size = size(log);
  if (w.first) w.log_at = log_size;  // the page has the tail from GET /api/runs/<name>
  while (log_size > w.log_at) {      // opened only when it grew
    const std::string text = readFrom(log, w.log_at);
    if (text.empty()) break;
    if (!send(sink, "log", {{"text", text}})) return false;
    sent = true;
  }
  w.first = false;
  const auto now = std::chrono::steady_clock::now();
  if (sent) {
    w.last_sent = now;
  } else if (now - w.last_sent > kPing) {
    static constexpr char kComment[] = ": ping\n\n";
    if (!sink.write(kComment, sizeof kComment - 1)) return false;
    w.last_sent = now;
  }
  return true;
}

}  // namespace

void addLiveUpdates(httplib::Server& s, WebApp& app) {
  s.Get(R"(/api/runs/([^/]+)/events)", guarded([&](const auto& req, auto& res) {
          auto w = std::make_shared<Watch>();
          w->run = req.matches[1].str();
          w->dir = app.runs.runPath(w->run);
          auto watcher = watcherOf(app.runs, w->run, w->dir);
          w->seen = watcher->version();  // before the first poll: nothing is missed
          res.set_header("Cache-Control", "no-cache");
          res.set_header("X-Accel-Buffering", "no");
          res.set_chunked_content_provider(
              "text/event-stream", [w, watcher](std::size_t, httplib::DataSink& sink) {
                if (!sink.is_writable()) return false;  // the page has gone
                if (!w->first) watcher->waitForChange(w->seen, kGoneCheck);
                try {
                  return sink.is_writable() && poll(*watcher, *w, sink);
                } catch (const std::exception&) {
                  return false;  // the run folder vanished: the page reconnects and learns it
                }
              });
        }));
}

}  // namespace reach::web
