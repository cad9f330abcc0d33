// ServerPool on its own, against real reach-servers: sessions placed round robin, one
// BatchStep per server, a lost server's sessions recreated elsewhere and reset through the
// user's hooks, failures that retrying does not cure thrown at once.
#include "server_pool.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "env_test_support.h"

namespace reach::agent {
namespace {

using test::fastRecovery;
using test::startServer;

v1::SessionOptions options() {
  v1::SessionOptions o;
  o.set_default_target_mode(v1::TARGET_MODE_FIXED);
  return o;
}

void resetItem(v1::BatchItem& item) {
  item.set_reset(true);
  item.mutable_reset_request()->set_target_mode(v1::TARGET_MODE_FIXED);
}

// Resets with the fixed target and records what the pool asked, in order.
struct RecordingUser final : SessionUser {
  std::vector<int> recreated, filled, accepted;
  void sessionRecreated(int env) override { recreated.push_back(env); }
  void fillReset(int env, v1::BatchItem& item) override {
    filled.push_back(env);
    resetItem(item);
  }
  void acceptReset(int env, const v1::BatchItemResult& r) override {
    EXPECT_TRUE(r.has_reset_observation());
    accepted.push_back(env);
  }
};

std::vector<int> servers(const ServerPool& pool) {
  return {pool.envServers().begin(), pool.envServers().end()};
}

// Resets every env in one batch; returns the envs in the order their results came.
std::vector<int> resetAll(ServerPool& pool, int n, ServerPool::Failed& failed) {
  pool.begin();
  for (int i = 0; i < n; ++i) resetItem(pool.add(i));
  failed = pool.call();
  std::vector<int> answered;
  pool.forEachResult([&](int env, const v1::BatchItemResult& r) {
    EXPECT_TRUE(r.has_reset_observation());
    answered.push_back(env);
  });
  return answered;
}

TEST(ServerPoolTest, PlacesSessionsRoundRobinAndCallsEachServerOnce) {
  auto s0 = startServer();
  auto s1 = startServer();
  GrpcEnvStats stats;
  ServerPool pool(fastRecovery({s0.address, s1.address}, 3), options(), stats);
  EXPECT_EQ(pool.addresses(), (std::vector<std::string>{s0.address, s1.address}));
  EXPECT_EQ(servers(pool), (std::vector<int>{0, 1, 0}));
  EXPECT_TRUE(pool.readSpec().has_table());
  RecordingUser user;
  pool.openSessions(user);
  EXPECT_EQ(stats.sessions_created, 3u);
  ServerPool::Failed failed;
  EXPECT_EQ(resetAll(pool, 3, failed), (std::vector<int>{0, 2, 1}));  // server by server
  EXPECT_TRUE(failed.servers.empty());
  EXPECT_TRUE(failed.envs.empty());
  EXPECT_EQ(stats.round_trips, 2u);
  EXPECT_TRUE(pool.recover(failed.servers, user).empty());
  EXPECT_TRUE(user.recreated.empty() && user.filled.empty() && user.accepted.empty());
  v1::BatchItem item;
  resetItem(item);
  EXPECT_TRUE(pool.callAlone(1, item, "probe").has_reset_observation());
  pool.closeSessions();
}

TEST(ServerPoolTest, LostServerSessionsMoveAndAreResetThroughTheUser) {
  auto s0 = startServer();
  auto s1 = startServer();
  GrpcEnvStats stats;
  ServerPool pool(fastRecovery({s0.address, s1.address}, 4), options(), stats);
  RecordingUser user;
  pool.openSessions(user);
  s1.process->kill();
  ServerPool::Failed failed;
  EXPECT_EQ(resetAll(pool, 4, failed), (std::vector<int>{0, 2}));
  EXPECT_EQ(failed.servers, std::vector<int>{1});
  EXPECT_EQ(failed.envs, (std::vector<int>{1, 3}));
  EXPECT_EQ(pool.recover(failed.servers, user), (std::vector<int>{1, 3}));
  // Server 1 stays away past failover_after: its envs now live on server 0.
  EXPECT_EQ(servers(pool), (std::vector<int>{0, 0, 0, 0}));
  EXPECT_EQ(user.recreated, (std::vector<int>{1, 3}));
  EXPECT_EQ(user.filled, (std::vector<int>{1, 3}));
  EXPECT_EQ(user.accepted, (std::vector<int>{1, 3}));
  EXPECT_EQ(stats.reconnects, 1u);
  EXPECT_EQ(stats.failovers, 1u);
  EXPECT_EQ(stats.sessions_created, 6u);
  EXPECT_EQ(resetAll(pool, 4, failed), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(failed.servers.empty());
}

TEST(ServerPoolTest, RejectedBatchIsThrownNotRetried) {
  auto s0 = startServer();
  GrpcEnvStats stats;
  ServerPool pool(fastRecovery({s0.address}, 1), options(), stats);
  RecordingUser user;
  pool.openSessions(user);
  pool.begin();
  v1::BatchItem& item = pool.add(0);
  item.set_reset_after(true);  // without execute: INVALID_ARGUMENT
  const ServerPool::Failed failed = pool.call();
  ASSERT_EQ(failed.servers, std::vector<int>{0});
  try {
    pool.recover(failed.servers, user);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("BatchStep on " + s0.address), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(stats.reconnects, 0u);
  EXPECT_TRUE(user.recreated.empty());
}

TEST(ServerPoolTest, CallAloneNamesWhatAndTheServerWhenItFails) {
  auto s0 = startServer();
  GrpcEnvStats stats;
  ServerPool pool(fastRecovery({s0.address}, 1), options(), stats);
  RecordingUser user;
  pool.openSessions(user);
  s0.process->kill();
  v1::BatchItem item;
  resetItem(item);
  try {
    pool.callAlone(0, item, "probe");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("GrpcVecEnv: probe from " + s0.address), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace reach::agent
