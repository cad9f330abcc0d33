// GrpcVecEnv over TLS with a client certificate and a token, and its call deadlines against
// a server that stops answering (SIGSTOP): the step fails over or recovers instead of hanging.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <thread>

#include "env_test_support.h"
#include "reach/agent/grpc_vec_env.h"
#include "reach/common/child_process.h"
#include "reach/common/rng.h"
#include "test_certs.h"

namespace reach::agent {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using namespace reach::agent::test;

const std::string kToken = "token-for-the-env-test-0123456789";

TEST(EnvSecurityTest, StepsEpisodesOverTlsWithClientCertificateAndToken) {
  if (!testing::opensslAvailable()) GTEST_SKIP() << "no openssl command line tool";
  testing::TestCerts certs;
  auto server =
      startServer({"--tls-cert", certs.server_cert, "--tls-key", certs.server_key,
                   "--tls-client-ca", certs.ca, "--token-file", certs.write("token", kToken)});
  GrpcEnvConfig c;
  c.servers = {server.address};
  c.num_envs = 3;
  c.seed = 11;
  c.security.tls_ca_file = certs.ca;
  c.security.tls_cert_file = certs.client_cert;
  c.security.tls_key_file = certs.client_key;
  c.security.token = kToken;
  {
    GrpcVecEnv env(c);
    Buffers b(env);
    Rng rng(4);
    for (int episode = 0; episode < 4; ++episode) {
      env.reset(b.all, b.seeds, b.obs);
      b.randomActions(rng);
      env.step(b.actions, b.step);
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(b.step.terminated[i], 1);
        EXPECT_EQ(b.step.dropped[i], 0);
        EXPECT_NEAR(b.step.distance(i), goalDistance(b.step.obs, i), 1e-5);
        EXPECT_GT(b.step.distance(i), 0.0);
      }
    }
    EXPECT_EQ(env.stats().steps, 4u);
    EXPECT_EQ(env.stats().reconnects, 0u);
  }
  // A wrong token is not a server failure to retry: the env refuses at once, and says why.
  c.security.token = "not-the-token-of-this-server-000";
  const auto start = Clock::now();
  try {
    GrpcVecEnv env(c);
    ADD_FAILURE() << "a wrong token was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("UNAUTHENTICATED"), std::string::npos) << e.what();
  }
  EXPECT_LT(Clock::now() - start, 5s);
}

// Short enough that a stopped server is noticed quickly, long enough (seconds) that a live
// server on a loaded 2-core machine with CPU steal never misses it.
GrpcEnvConfig shortDeadlines(std::vector<std::string> servers, int n) {
  GrpcEnvConfig c = fastRecovery(std::move(servers), n);
  c.deadlines.call = 1500ms;
  c.deadlines.create = 1500ms;
  c.reconnect.max_backoff = 100ms;
  c.reconnect.failover_after = 10s;
  c.reconnect.give_up_after = 20s;
  return c;
}

// Whether every thread of pid is stopped ('T' in /proc/PID/task/TID/stat).
bool allThreadsStopped(pid_t pid) {
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator(tasks, ec)) {
    std::ifstream stat(task.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const auto paren = line.rfind(')');  // the name in parentheses may hold spaces
    if (paren == std::string::npos || paren + 2 >= line.size() || line[paren + 2] != 'T')
      return false;
  }
  return !ec;
}

// SIGSTOP, and back only once every thread has stopped: kill() returns before the signal is
// taken, and on a loaded machine a running server thread could still answer a call sent
// meanwhile. SIGCONT on scope exit, so a failed assertion never leaves a stopped server.
struct Stopped {
  pid_t pid;
  explicit Stopped(pid_t p) : pid(p) {
    ::kill(pid, SIGSTOP);
    const auto deadline = Clock::now() + 5s;
    while (!allThreadsStopped(pid) && Clock::now() < deadline) std::this_thread::sleep_for(1ms);
    EXPECT_TRUE(allThreadsStopped(pid)) << "the server did not stop within 5 s";
  }
  ~Stopped() { ::kill(pid, SIGCONT); }
};

TEST(EnvDeadlineTest, HungServerMissesTheDeadlineAndIsRecoveredOnceItAnswers) {
  auto server = startServer();
  GrpcVecEnv env(shortDeadlines({server.address}, 2));
  Buffers b(env);
  Rng rng(3);
  env.reset(b.all, b.seeds, b.obs);
  const auto start = Clock::now();
  {
    Stopped stopped(server.process->pid());
    std::thread resume([&] {
      std::this_thread::sleep_for(3s);  // past the deadline, then some reconnect attempts
      ::kill(server.process->pid(), SIGCONT);
    });
    b.randomActions(rng);
    env.step(b.actions, b.step);  // deadline, then reconnect attempts until SIGCONT
    resume.join();
  }
  const auto took = Clock::now() - start;
  EXPECT_GE(took, 3s);  // it did wait for the server rather than give up
  EXPECT_LT(took, 10s);
  EXPECT_EQ(env.stats().reconnects, 1u);
  EXPECT_EQ(env.stats().dropped_episodes, 2u);
  EXPECT_EQ(b.step.dropped[0], 1);
  EXPECT_EQ(b.step.dropped[1], 1);
  env.reset(b.all, b.seeds, b.obs);
  env.step(b.actions, b.step);
  EXPECT_EQ(b.step.dropped[0], 0);
  EXPECT_EQ(b.step.terminated[1], 1);
}

TEST(EnvDeadlineTest, HungServerLosesItsSessionsToTheOtherServer) {
  auto s0 = startServer();
  auto s1 = startServer();
  auto c = shortDeadlines({s0.address, s1.address}, 4);
  c.reconnect.failover_after = 500ms;
  GrpcVecEnv env(c);
  Buffers b(env);
  Rng rng(8);
  env.reset(b.all, b.seeds, b.obs);
  Stopped stopped(s1.process->pid());
  const auto start = Clock::now();
  b.randomActions(rng);
  env.step(b.actions, b.step);
  EXPECT_LT(Clock::now() - start, 8s);
  EXPECT_EQ(env.stats().failovers, 1u);
  const std::vector<int> expected{0, 0, 0, 0};
  EXPECT_EQ(std::vector<int>(env.envServers().begin(), env.envServers().end()), expected);
  EXPECT_EQ(b.step.dropped[0], 0);
  EXPECT_EQ(b.step.dropped[1], 1);
  EXPECT_EQ(b.step.dropped[3], 1);
  env.reset(b.all, b.seeds, b.obs);
  env.step(b.actions, b.step);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(b.step.dropped[i], 0) << i;
}

}  // namespace
}  // namespace reach::agent
