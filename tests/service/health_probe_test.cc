// reach-health-probe as a child process: its exit status against the real reach-server
// (plaintext and TLS), a dead port, and a stand-in health service for the statuses and
// delays a healthy reach-server never shows.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dead_port.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "reach/common/child_process.h"
#include "server_process.h"
#include "test_certs.h"

namespace reach::testing {
namespace {

using namespace std::chrono_literals;
namespace health = grpc::health::v1;

struct ProbeResult {
  int exit_status = -1;
  std::string output;  // stdout and stderr
};

ProbeResult runProbe(std::vector<std::string> args) {
  ChildProcess::Options options;
  options.capture_stderr = true;
  auto child = ChildProcess::start(REACH_HEALTH_PROBE_BIN, args, std::move(options));
  ProbeResult r;
  const auto status = child->wait(30s);
  r.exit_status = status ? *status : child->kill();
  for (const auto& line : child->output()) r.output += line + "\n";
  return r;
}

TEST(HealthProbeTest, ServingServerExitsZero) {
  ServerProcess server;
  // A deadline far above the 2 s default: this checks exit statuses, and the default flaked
  // once on a 2-core machine under CPU steal.
  const std::string patient = "20000";
  for (const char* service : {"", "reach.v1.ReachSim"}) {
    const auto r =
        runProbe({"--addr", server.address(), "--service", service, "--timeout-ms", patient});
    EXPECT_EQ(r.exit_status, 0) << service << ": " << r.output;
    EXPECT_NE(r.output.find("SERVING"), std::string::npos) << r.output;
  }
  // The server does not know the service: the call fails (NOT_FOUND), no status to report.
  const auto unknown = runProbe(
      {"--addr", server.address(), "--service", "no.such.Service", "--timeout-ms", patient});
  EXPECT_EQ(unknown.exit_status, 2) << unknown.output;
}

TEST(HealthProbeTest, DeadPortExitsTwoQuickly) {
  const DeadPort dead;
  const std::string address = dead.address();
  const auto start = std::chrono::steady_clock::now();
  const auto r = runProbe({"--addr", address, "--timeout-ms", "10000"});
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("Check failed"), std::string::npos) << r.output;
  // A refused connection fails the call at once instead of waiting for the deadline.
  EXPECT_LT(elapsed, 8s);
}

TEST(HealthProbeTest, UsageErrorsExitTwo) {
  EXPECT_EQ(runProbe({}).exit_status, 2);  // --addr is required
  EXPECT_EQ(runProbe({"--addr", "127.0.0.1:1", "--timeout-ms", "0"}).exit_status, 2);
  const auto missing = runProbe({"--addr", "127.0.0.1:1", "--tls-ca", "/nonexistent/ca.pem"});
  EXPECT_EQ(missing.exit_status, 2);
  EXPECT_NE(missing.output.find("--tls-ca"), std::string::npos) << missing.output;
}

// Answers Check with a settable status after a settable delay.
class StandInHealth final : public health::Health::Service {
 public:
  std::atomic<int> status{health::HealthCheckResponse::SERVING};
  std::atomic<int> delay_ms{0};

  grpc::Status Check(grpc::ServerContext*, const health::HealthCheckRequest*,
                     health::HealthCheckResponse* resp) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms.load()));
    resp->set_status(static_cast<health::HealthCheckResponse::ServingStatus>(status.load()));
    return grpc::Status::OK;
  }
};

class StandInServer {
 public:
  StandInServer() {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(&service);
    server_ = builder.BuildAndStart();
    if (!server_ || port_ == 0) throw std::runtime_error("stand-in health server did not start");
  }
  ~StandInServer() { server_->Shutdown(std::chrono::system_clock::now() + 1s); }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

  StandInHealth service;

 private:
  int port_ = 0;
  std::unique_ptr<grpc::Server> server_;
};

TEST(HealthProbeTest, OtherStatusesExitOne) {
  StandInServer server;
  EXPECT_EQ(runProbe({"--addr", server.address()}).exit_status, 0);
  for (auto status :
       {health::HealthCheckResponse::NOT_SERVING, health::HealthCheckResponse::UNKNOWN,
        health::HealthCheckResponse::SERVICE_UNKNOWN}) {
    server.service.status = status;
    const auto r = runProbe({"--addr", server.address()});
    EXPECT_EQ(r.exit_status, 1) << r.output;
    EXPECT_NE(r.output.find(health::HealthCheckResponse::ServingStatus_Name(status)),
              std::string::npos)
        << r.output;
  }
}

TEST(HealthProbeTest, SlowAnswerPastTheTimeoutExitsTwo) {
  StandInServer server;
  server.service.delay_ms = 3000;
  const auto start = std::chrono::steady_clock::now();
  const auto r = runProbe({"--addr", server.address(), "--timeout-ms", "300"});
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("code 4"), std::string::npos) << r.output;  // DEADLINE_EXCEEDED
  EXPECT_LT(elapsed, 2500ms);
}

TEST(HealthProbeTest, TlsWithTheCaAndClientCertificate) {
  if (!opensslAvailable()) GTEST_SKIP() << "no openssl command line tool";
  TestCerts certs;
  ServerProcess server({"--tls-cert", certs.server_cert, "--tls-key", certs.server_key,
                        "--tls-client-ca", certs.ca});
  const std::vector<std::string> client = {"--addr",    server.address(), "--tls-ca",
                                           certs.ca,    "--tls-cert",     certs.client_cert,
                                           "--tls-key", certs.client_key};
  const auto ok = runProbe(client);
  EXPECT_EQ(ok.exit_status, 0) << ok.output;
  auto renamed = client;
  renamed.insert(renamed.end(), {"--tls-server-name", "reach.test"});  // in the certificate
  EXPECT_EQ(runProbe(renamed).exit_status, 0);
  auto wrong_name = client;
  wrong_name.insert(wrong_name.end(), {"--tls-server-name", "not-in-the-certificate.test"});
  EXPECT_EQ(runProbe(wrong_name).exit_status, 2);
  // No client certificate, plaintext, a foreign CA: the handshake fails, so does the check.
  EXPECT_EQ(runProbe({"--addr", server.address(), "--tls-ca", certs.ca}).exit_status, 2);
  EXPECT_EQ(runProbe({"--addr", server.address()}).exit_status, 2);
  auto foreign = client;
  foreign[3] = certs.other_ca;
  EXPECT_EQ(runProbe(foreign).exit_status, 2);
}

}  // namespace
}  // namespace reach::testing
