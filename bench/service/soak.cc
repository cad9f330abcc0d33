// reach-soak: many clients against one reach-server for a while, reporting per minute the
// calls made, the errors, p50/p99 latency and the server's resident memory; it stops by
// itself. Every client owns a session and loops Reset + Execute (a one-step episode, as the
// trainer's) on its own channel. A soak, not a benchmark: scripts/soak.sh runs it.
// Usage: reach-soak [--clients 64] [--minutes 10] [--server HOST:PORT (default: starts one)]
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "reach/common/rng.h"
#include "reach/v1/reach.grpc.pb.h"
#include "server_process.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Minute {
  std::vector<double> latency_us;
  long errors = 0;
};

// The server's resident set, from /proc (0 where it cannot be read).
long residentKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  long kb = 0;
  while (in >> key) {
    if (key == "VmRSS:") {
      in >> kb;
      return kb;
    }
    in.ignore(1 << 12, '\n');
  }
  return 0;
}

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  int clients = 64;
  double minutes = 10;
  std::string address;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--clients")
      clients = std::atoi(argv[i + 1]);
    else if (k == "--minutes")
      minutes = std::atof(argv[i + 1]);
    else if (k == "--server")
      address = argv[i + 1];
    else {
      std::fprintf(stderr, "usage: reach-soak [--clients N] [--minutes M] [--server HOST:PORT]\n");
      return 2;
    }
  }
  if (clients < 1 || clients > 1024 || !(minutes > 0) || minutes > 24 * 60) {
    std::fprintf(stderr, "reach-soak: clients 1..1024, minutes > 0 (at most a day)\n");
    return 2;
  }
  std::optional<reach::testing::ServerProcess> server;
  if (address.empty()) {
    server.emplace(std::vector<std::string>{"--max-sessions", std::to_string(clients + 8)});
    address = server->address();
  }
  const int total_minutes = static_cast<int>(std::ceil(minutes));
  std::vector<Minute> per_minute(total_minutes);
  std::mutex mu;
  const auto t0 = Clock::now();
  const Clock::time_point end = t0 + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(minutes * 60.0));
  std::atomic<long> setup_errors{0};
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&, c] {
      auto stub = reach::v1::ReachSim::NewStub(
          grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
      reach::v1::CreateSessionRequest create;
      create.set_seed(static_cast<std::uint64_t>(c + 1));
      reach::v1::CreateSessionResponse session;
      grpc::ClientContext cctx;
      if (!stub->CreateSession(&cctx, create, &session).ok()) {
        ++setup_errors;
        return;
      }
      reach::Rng rng(static_cast<std::uint64_t>(c) + 100);
      std::vector<double> local;
      long local_errors = 0;
      int minute = 0;
      const auto flush = [&] {
        std::lock_guard lock(mu);
        auto& m = per_minute[std::min(minute, total_minutes - 1)];
        m.latency_us.insert(m.latency_us.end(), local.begin(), local.end());
        m.errors += local_errors;
        local.clear();
        local_errors = 0;
      };
      while (Clock::now() < end) {
        const int now_minute =
            static_cast<int>(std::chrono::duration<double>(Clock::now() - t0).count() / 60.0);
        if (now_minute != minute) {
          flush();
          minute = now_minute;
        }
        reach::v1::ResetRequest reset;
        reset.set_session_id(session.session_id());
        reset.set_seed(rng.next());
        reach::v1::ResetResponse reset_resp;
        reach::v1::ExecuteRequest exec;
        exec.set_session_id(session.session_id());
        for (int j = 0; j < 6; ++j) exec.add_joint_targets(rng.uniform(-1.0, 1.0));
        reach::v1::ExecuteResponse exec_resp;
        const auto a = Clock::now();
        grpc::ClientContext rctx, ectx;
        rctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
        ectx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
        const bool ok = stub->Reset(&rctx, reset, &reset_resp).ok() &&
                        stub->Execute(&ectx, exec, &exec_resp).ok();
        if (!ok) ++local_errors;
        local.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
      }
      flush();
      reach::v1::CloseSessionRequest close;
      close.set_session_id(session.session_id());
      reach::v1::CloseSessionResponse closed;
      grpc::ClientContext xctx;
      stub->CloseSession(&xctx, close, &closed);
    });
  }
  // Memory once a minute, while the clients run.
  std::vector<long> rss_kb;
  for (int m = 1; m <= total_minutes; ++m) {
    const Clock::time_point mark = t0 + std::chrono::minutes(m);
    std::this_thread::sleep_until(std::min(end, mark));
    rss_kb.push_back(server ? residentKb(server->pid()) : 0);
  }
  for (auto& t : threads) t.join();
  std::printf("reach-soak: %d clients, %.1f min against %s (Reset + Execute per episode)\n",
              clients, minutes, address.c_str());
  std::printf(
      "| minute | episodes | episodes/s | errors | p50 (ms) | p99 (ms) | server RSS (MB) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  long errors = setup_errors;
  for (int m = 0; m < total_minutes; ++m) {
    Minute& x = per_minute[m];
    const double seconds = std::min(60.0, minutes * 60.0 - 60.0 * m);
    errors += x.errors;
    std::printf("| %d | %zu | %.0f | %ld | %.2f | %.2f | %.1f |\n", m + 1, x.latency_us.size(),
                static_cast<double>(x.latency_us.size()) / seconds, x.errors,
                percentile(x.latency_us, 0.5) / 1e3, percentile(x.latency_us, 0.99) / 1e3,
                rss_kb[m] / 1024.0);
  }
  const double first_p99 = percentile(per_minute.front().latency_us, 0.99);
  const double last_p99 = percentile(per_minute.back().latency_us, 0.99);
  const double growth_mb = (rss_kb.back() - rss_kb.front()) / 1024.0;
  std::printf(
      "errors %ld; p99 last minute / first %.2f; server memory after the first minute %+.1f MB\n",
      errors, first_p99 > 0 ? last_p99 / first_p99 : 0.0, growth_mb);
  const bool pass = errors == 0 && last_p99 <= 2 * first_p99 && growth_mb < 20;
  std::printf("%s\n",
              pass ? "soak: passed (0 errors, p99 within 2x, growth < 20 MB)" : "soak: FAILED");
  return pass ? 0 : 1;
}
