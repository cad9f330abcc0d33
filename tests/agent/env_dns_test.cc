// dns:///NAME:PORT server entries: parsing, the system resolver, one server per address of a
// name, an address that refuses at start, and re-resolution when a replica is replaced.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "dead_port.h"
#include "env_test_support.h"
#include "reach/agent/grpc_vec_env.h"
#include "reach/agent/server_names.h"
#include "reach/common/child_process.h"
#include "reach/common/rng.h"
#include "test_certs.h"

namespace reach::agent {
namespace {

using namespace std::chrono_literals;
using namespace reach::agent::test;

// A name whose answer the test changes, as a DNS server would when replicas come and go.
class FakeDns {
 public:
  explicit FakeDns(std::vector<std::string> answer) : answer_(std::move(answer)) {}
  void set(std::vector<std::string> answer) {
    std::lock_guard lock(mu_);
    answer_ = std::move(answer);
  }
  int lookups() const {
    std::lock_guard lock(mu_);
    return lookups_;
  }
  NameResolver resolver() {
    return [this](const std::string& host, const std::string&) {
      std::lock_guard lock(mu_);
      ++lookups_;
      if (host != "replicas") throw std::runtime_error("unknown host");
      return answer_;
    };
  }

 private:
  mutable std::mutex mu_;
  std::vector<std::string> answer_;
  int lookups_ = 0;
};

GrpcEnvConfig configFor(std::vector<std::string> servers, int n) {
  GrpcEnvConfig c = fastRecovery(std::move(servers), n, 11);
  c.reconnect.resolve_every = 100ms;
  return c;
}

// Resets every env and takes one random step; checks each distance against the observation
// and returns which envs' episodes were dropped (their server was lost during the step).
std::vector<int> resetAndStep(GrpcVecEnv& env, std::uint64_t seed) {
  const int n = env.numEnvs();
  rl::GoalObservationBatch obs;
  rl::StepBatch step;
  obs.resize(env.spec(), n);
  step.resize(env.spec(), n);
  std::vector<std::uint8_t> all(n, 1);
  std::vector<std::optional<std::uint64_t>> seeds(n);
  env.reset(all, seeds, obs);
  Rng rng(seed);
  rl::MatR actions(env.spec().action_dim, n);
  for (int c = 0; c < n; ++c) {
    for (int r = 0; r < actions.rows(); ++r)
      actions(r, c) = static_cast<rl::Real>(rng.uniform(-1, 1));
  }
  env.step(actions, step);
  std::vector<int> dropped(n);
  for (int i = 0; i < n; ++i) {
    dropped[i] = step.dropped[i];
    if (dropped[i]) continue;
    const double d =
        (step.obs.achieved_goal.col(i).cast<double>() - step.obs.desired_goal.col(i).cast<double>())
            .norm();
    EXPECT_NEAR(step.distance(i), d, 1e-5) << "env " << i;
  }
  return dropped;
}

std::vector<int> none(int n) { return std::vector<int>(n, 0); }

bool anyContains(const std::vector<std::string>& lines, const std::string& part) {
  for (const auto& l : lines) {
    if (l.find(part) != std::string::npos) return true;
  }
  return false;
}

TEST(DnsNameTest, ParsesOnlyTheDnsScheme) {
  EXPECT_FALSE(parseDnsName("server:50051"));
  EXPECT_FALSE(parseDnsName("10.0.0.1:50051"));
  const auto n = parseDnsName("dns:///server:50051");
  ASSERT_TRUE(n);
  EXPECT_EQ(n->host, "server");
  EXPECT_EQ(n->port, "50051");
  const auto v6 = parseDnsName("dns:///[::1]:7");
  ASSERT_TRUE(v6);
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(dnsEntry(*v6), "dns:///[::1]:7");
  for (const char* bad :
       {"dns://8.8.8.8/server:50051", "dns:server:50051", "dns:///server", "dns:///server:0",
        "dns:///server:65536", "dns:///server:5x", "dns:///:50051", "dns:///::1:50051"}) {
    EXPECT_THROW(parseDnsName(bad), std::invalid_argument) << bad;
  }
}

TEST(DnsNameTest, SystemResolverFormatsSortsAndDedupes) {
  EXPECT_EQ(resolveSystem("127.0.0.1", "5"), std::vector<std::string>{"127.0.0.1:5"});
  EXPECT_EQ(resolveSystem("::1", "5"), std::vector<std::string>{"[::1]:5"});
  // localhost: IPv4 when there is any, where reach-server listens by default.
  EXPECT_EQ(resolveSystem("localhost", "9"), std::vector<std::string>{"127.0.0.1:9"});
  const NameResolver twice = [](const std::string&, const std::string&) {
    return std::vector<std::string>{"10.0.0.2:1", "10.0.0.1:1", "10.0.0.2:1"};
  };
  EXPECT_EQ(resolveName({"x", "1"}, twice), (std::vector<std::string>{"10.0.0.1:1", "10.0.0.2:1"}));
  const NameResolver nothing = [](const std::string&, const std::string&) {
    return std::vector<std::string>{};
  };
  EXPECT_THROW(resolveName({"x", "1"}, nothing), std::runtime_error);
}

TEST(EnvDnsTest, LocalhostResolvesAndSteps) {
  auto server = startServer();
  auto c = configFor({"dns:///localhost:" + std::to_string(server.port)}, 3);
  std::vector<std::string> events;
  c.log = [&](const std::string& m) { events.push_back(m); };
  GrpcVecEnv env(c);
  EXPECT_EQ(env.serverAddresses(), std::vector<std::string>{server.address});
  EXPECT_TRUE(anyContains(events, "resolves to 1 servers: " + server.address));
  EXPECT_EQ(resetAndStep(env, 1), none(3));
  EXPECT_EQ(env.stats().sessions_created, 3u);
  EXPECT_EQ(env.stats().reconnects, 0u);
}

TEST(EnvDnsTest, UnresolvableNameIsAClearError) {
  auto c = configFor({"dns:///no-such-host.invalid:50051"}, 1);
  try {
    GrpcVecEnv env(c);
    FAIL() << "an unresolvable name made an env";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("dns:///no-such-host.invalid:50051 does not resolve"), std::string::npos)
        << what;
  }
  c.servers = {"dns://1.1.1.1/server:50051"};
  EXPECT_THROW(GrpcVecEnv{c}, std::invalid_argument);
}

TEST(EnvDnsTest, SessionsSpreadOverEveryAddressOfTheName) {
  auto s0 = startServer();
  auto s1 = startServer();
  FakeDns dns({s1.address, s0.address, s0.address});
  auto c = configFor({"dns:///replicas:50051"}, 5);
  c.resolve = dns.resolver();
  GrpcVecEnv env(c);
  auto sorted = std::vector<std::string>{s0.address, s1.address};
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(env.serverAddresses(), sorted);
  const std::vector<int> expected{0, 1, 0, 1, 0};
  EXPECT_EQ(std::vector<int>(env.envServers().begin(), env.envServers().end()), expected);
  EXPECT_EQ(resetAndStep(env, 2), none(5));
  EXPECT_EQ(env.stats().round_trips, 4u);  // one call per replica for reset and for step
  EXPECT_EQ(dns.lookups(), 1);             // no recovery, no second lookup
}

// A stale address (a replica that is gone) next to a live one: the env starts anyway, its
// sessions fail over to the live address.
TEST(EnvDnsTest, AddressRefusingAtStartFailsOverToTheOthers) {
  auto live = startServer();
  testing::DeadPort dead;
  FakeDns dns({dead.address(), live.address});
  auto c = configFor({"dns:///replicas:50051"}, 4);
  c.resolve = dns.resolver();
  GrpcVecEnv env(c);
  const auto addresses = env.serverAddresses();
  ASSERT_EQ(addresses.size(), 2u);
  const int live_index = addresses[0] == live.address ? 0 : 1;
  EXPECT_EQ(env.stats().failovers, 1u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(env.envServers()[i], live_index) << "env " << i;
  EXPECT_EQ(resetAndStep(env, 3), none(4));
}

// The only replica dies and a replacement comes up on another address: the recovery's
// re-resolution finds it and the sessions move there.
TEST(EnvDnsTest, RecoveryResolvesAgainAndMovesToAReplacement) {
  auto first = startServer();
  FakeDns dns({first.address});
  auto c = configFor({"dns:///replicas:50051"}, 3);
  c.resolve = dns.resolver();
  std::vector<std::string> events;
  c.log = [&](const std::string& m) { events.push_back(m); };
  GrpcVecEnv env(c);
  EXPECT_EQ(resetAndStep(env, 4), none(3));
  EXPECT_EQ(dns.lookups(), 1);

  first.process->kill();
  auto replacement = startServer();
  dns.set({replacement.address});
  // The last step already reset every env (fold_resets), so the loss shows in the step:
  // every episode in flight is dropped.
  EXPECT_EQ(resetAndStep(env, 5), std::vector<int>(3, 1));

  EXPECT_EQ(env.serverAddresses(), (std::vector<std::string>{first.address, replacement.address}));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(env.envServers()[i], 1) << "env " << i;
  EXPECT_EQ(env.stats().failovers, 1u);
  EXPECT_GE(dns.lookups(), 2);
  EXPECT_TRUE(anyContains(events, "now resolves to 1 servers: " + replacement.address + " (new: " +
                                      replacement.address + "; gone: " + first.address + ")"));
  EXPECT_EQ(resetAndStep(env, 6), none(3));
}

// A replica that stays listed but dies is still given up after failover_after; a lookup
// that fails meanwhile keeps the known servers.
TEST(EnvDnsTest, FailedReResolutionKeepsTheKnownServers) {
  auto s0 = startServer();
  auto s1 = startServer();
  FakeDns dns({s0.address, s1.address});
  auto c = configFor({"dns:///replicas:50051"}, 4);
  c.resolve = dns.resolver();
  std::vector<std::string> events;
  c.log = [&](const std::string& m) { events.push_back(m); };
  GrpcVecEnv env(c);
  EXPECT_EQ(resetAndStep(env, 7), none(4));
  const int dead_index = 0;  // envs 0 and 2 live there
  (env.serverAddresses()[dead_index] == s0.address ? s0 : s1).process->kill();
  dns.set({});  // resolves to nothing for now
  EXPECT_EQ(resetAndStep(env, 8), (std::vector<int>{1, 0, 1, 0}));
  EXPECT_EQ(env.stats().failovers, 1u);
  EXPECT_EQ(env.serverAddresses().size(), 2u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(env.envServers()[i], 1 - dead_index) << "env " << i;
  EXPECT_TRUE(anyContains(events, "resolves to no address; keeping its 2 known servers"));
  EXPECT_EQ(resetAndStep(env, 10), none(4));
}

// TLS to the addresses of a name verifies the certificate against the name.
TEST(EnvDnsTest, TlsVerifiesTheNameNotTheAddress) {
  if (!testing::opensslAvailable()) GTEST_SKIP() << "no openssl command line tool";
  testing::TestCerts certs;
  auto server = startServer({"--tls-cert", certs.server_cert, "--tls-key", certs.server_key});
  const NameResolver to_server = [&](const std::string&, const std::string&) {
    return std::vector<std::string>{server.address};
  };
  auto c = configFor({"dns:///reach.test:50051"}, 2);  // a name in the certificate
  c.security.tls_ca_file = certs.ca;
  c.resolve = to_server;
  {
    GrpcVecEnv env(c);
    EXPECT_EQ(resetAndStep(env, 9), none(2));
  }
  c.servers = {"dns:///not-in-the-certificate.test:50051"};
  c.reconnect.give_up_after = 1500ms;
  EXPECT_THROW(GrpcVecEnv{c}, std::runtime_error);
}

}  // namespace
}  // namespace reach::agent
