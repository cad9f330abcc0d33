// Server-wide behaviour: session limit, idle expiry, configuration, refusing remote
// listening and taken ports, and a clean exit on SIGTERM/SIGINT.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "reach/common/child_process.h"
#include "server_process.h"
#include "test_client.h"

namespace reach::testing {
namespace {

grpc::Status tryCreate(Client& client, std::string* id) {
  v1::CreateSessionRequest req;
  v1::CreateSessionResponse resp;
  const grpc::Status st = client.stub().CreateSession(Client::context().get(), req, &resp);
  *id = resp.session_id();
  return st;
}

TEST(ServerLifecycleTest, SessionLimitIsResourceExhausted) {
  ServerProcess server({"--max-sessions", "3"});
  Client client(server.address());
  std::vector<std::string> ids(3);
  for (auto& id : ids) ASSERT_TRUE(tryCreate(client, &id).ok());
  std::string extra;
  const grpc::Status st = tryCreate(client, &extra);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(st.error_message().find("3 sessions"), std::string::npos) << st.error_message();
  client.reset(ids[0]);  // the existing sessions still work
  client.close(ids[1]);
  EXPECT_TRUE(tryCreate(client, &extra).ok());
}

TEST(ServerLifecycleTest, IdleSessionsExpire) {
  ServerProcess server({"--idle-timeout", "1"});
  Client client(server.address());
  const std::string idle = client.create(1);
  const std::string busy = client.create(2);
  client.reset(idle);
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(2500);
  while (std::chrono::steady_clock::now() < until) {
    client.observe(busy);  // calls keep a session alive
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  v1::ObserveRequest req;
  req.set_session_id(idle);
  v1::ObserveResponse resp;
  const grpc::Status st = client.stub().Observe(Client::context().get(), req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(st.error_message().find("expired"), std::string::npos) << st.error_message();
  EXPECT_NO_THROW(client.observe(busy));
}

TEST(ServerLifecycleTest, SigtermAndSigintExitCleanly) {
  for (int sig : {SIGTERM, SIGINT}) {
    ServerProcess server;
    Client client(server.address());
    const std::string id = client.create(1);
    client.reset(id);
    EXPECT_EQ(server.stop(sig), 0) << "signal " << sig;
  }
}

TEST(ServerLifecycleTest, RefusesNonLoopbackWithoutAllowRemote) {
  EXPECT_NE(ServerProcess::runToExit({"--listen", "0.0.0.0:0"}), 0);
  EXPECT_NE(ServerProcess::runToExit({"--listen", "not-an-address"}), 0);
  ServerProcess remote({"--allow-remote"});  // 127.0.0.1 with the flag is of course fine
  EXPECT_TRUE(remote.running());
}

// gRPC sets SO_REUSEPORT unless told not to: a second server on a taken port then started
// without a word and the kernel spread new connections, and so sessions, over both; two servers
// picking port 0 at once could even end up on one port (grpc/grpc#10755). A taken port must be
// refused, saying so, and the first server must go on.
TEST(ServerLifecycleTest, RefusesAPortAnotherServerListensOn) {
  ServerProcess first;
  ChildProcess::Options options;
  options.capture_stderr = true;
  auto second = ChildProcess::start(defaultServerBinary(), {"--listen", first.address()}, options);
  const auto status = second->wait(std::chrono::seconds(30));
  ASSERT_TRUE(status.has_value()) << "a second server runs on " << first.address();
  EXPECT_NE(*status, 0);
  std::string output;
  for (const auto& line : second->output()) output += line + "\n";
  EXPECT_NE(output.find("address in use"), std::string::npos) << output;
  ASSERT_TRUE(first.running());
  Client client(first.address());
  client.reset(client.create(1));
}

TEST(ServerLifecycleTest, RefusesBadOptions) {
  EXPECT_NE(ServerProcess::runToExit({"--max-sessions", "0"}), 0);
  EXPECT_NE(ServerProcess::runToExit({"--physics-rate", "1"}), 0);
  EXPECT_NE(ServerProcess::runToExit({"--scene", "/nonexistent/scene.yaml"}), 0);
  EXPECT_NE(ServerProcess::runToExit({"--no-such-option"}), 0);
  // Refused at start (exit status 2), not served with a timeout whose milliseconds overflow.
  EXPECT_EQ(ServerProcess::runToExit({"--listen", "127.0.0.1:0", "--idle-timeout", "1e300"}), 2);
}

TEST(ServerLifecycleTest, YamlConfigFileSetsOptionsAndCommandLineWins) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("reach-server-test-" + std::to_string(getpid()) + ".yaml");
  {
    std::ofstream f(path);
    f << "max-sessions: 5\nidle-timeout: 42\nlog-level: warn\n";
  }
  {
    ServerProcess server({"--config", path.string(), "--idle-timeout", "17"});
    const v1::Spec spec = Client(server.address()).spec();
    EXPECT_EQ(spec.max_sessions(), 5u);
    EXPECT_DOUBLE_EQ(spec.session_idle_timeout_s(), 17.0);
  }
  {
    std::ofstream f(path);
    f << "no-such-key: 1\n";
  }
  EXPECT_NE(ServerProcess::runToExit({"--config", path.string()}), 0);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace reach::testing
