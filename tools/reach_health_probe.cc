// reach-health-probe: one grpc.health.v1.Health/Check call, for container health checks and
// exec probes (plaintext or TLS, which the kubelet's own gRPC probe cannot do).
// Exit status: 0 SERVING, 1 any other serving status, 2 when the call (or its set-up) fails.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

#include "grpc/health/v1/health.grpc.pb.h"
#include "reach/common/rpc_channel.h"

namespace {

namespace health = grpc::health::v1;
using Clock = std::chrono::steady_clock;

constexpr int kServing = 0;
constexpr int kNotServing = 1;
constexpr int kFailed = 2;

struct Options {
  std::string addr;
  std::string service;  // "": the server as a whole
  int timeout_ms = 2000;
  reach::rpc::ClientSecurity security;
};

std::string describe(const Options& o) { return o.addr + " service '" + o.service + "'"; }

int probe(const Options& o) {
  const auto channel = reach::rpc::makeChannel(o.addr, o.security);
  auto stub = health::Health::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(o.timeout_ms));
  health::HealthCheckRequest req;
  req.set_service(o.service);
  health::HealthCheckResponse resp;
  const auto start = Clock::now();
  const grpc::Status st = stub->Check(&ctx, req, &resp);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start).count();
  if (!st.ok()) {
    std::fprintf(stderr, "reach-health-probe: %s: Check failed after %lld ms (code %d): %s\n",
                 describe(o).c_str(), static_cast<long long>(ms), static_cast<int>(st.error_code()),
                 st.error_message().c_str());
    return kFailed;
  }
  const std::string& name = health::HealthCheckResponse::ServingStatus_Name(resp.status());
  const bool serving = resp.status() == health::HealthCheckResponse::SERVING;
  std::fprintf(serving ? stdout : stderr, "reach-health-probe: %s: %s (%lld ms)\n",
               describe(o).c_str(), name.c_str(), static_cast<long long>(ms));
  return serving ? kServing : kNotServing;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "reach-health-probe: grpc.health.v1 Check against a reach-server; exit 0 SERVING, "
      "1 other status, 2 call failed"};
  Options o;
  app.add_option("--addr", o.addr, "server HOST:PORT")->required();
  app.add_option("--service", o.service, "service to check (default '': the whole server)");
  app.add_option("--timeout-ms", o.timeout_ms, "deadline of the call, connecting included")
      ->check(CLI::Range(1, 600000));
  auto& s = o.security;
  app.add_option("--tls-ca", s.tls_ca_file, "PEM CA that signed the server certificate: TLS");
  app.add_option("--tls-server-name", s.tls_server_name,
                 "name the server certificate must carry (default: the --addr host)");
  app.add_option("--tls-cert", s.tls_cert_file, "PEM client certificate (servers that verify)");
  app.add_option("--tls-key", s.tls_key_file, "PEM private key of --tls-cert");
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A probe that cannot run counts as a failed check, in the same exit status.
    app.exit(e);
    return kFailed;
  }
  try {
    return probe(o);
  } catch (const std::exception& e) {  // unreadable TLS files, impossible combinations
    std::fprintf(stderr, "reach-health-probe: %s: %s\n", describe(o).c_str(), e.what());
    return kFailed;
  }
}
