#include "env_test_support.h"

namespace reach::agent::test {

using namespace std::chrono_literals;

LocalReachServer startServer(std::vector<std::string> args, std::vector<std::string> env,
                             const std::string& log_level) {
  args.insert(args.end(), {"--threads", "2", "--log-level", log_level});
  ChildProcess::Options options;
  options.extra_env = std::move(env);
  return startLocalReachServer(REACH_SERVER_BIN, args, 60s, std::move(options));
}

Buffers::Buffers(const rl::VecGoalEnv& env) {
  const int n = env.numEnvs();
  obs.resize(env.spec(), n);
  step.resize(env.spec(), n);
  all.assign(n, 1);
  seeds.assign(n, std::nullopt);
  actions = rl::MatR::Zero(env.spec().action_dim, n);
}

void Buffers::randomActions(Rng& rng) {
  for (int c = 0; c < actions.cols(); ++c) {
    for (int r = 0; r < actions.rows(); ++r) {
      actions(r, c) = static_cast<rl::Real>(rng.uniform(-1, 1));
    }
  }
}

double goalDistance(const rl::GoalObservationBatch& o, int col) {
  return (o.achieved_goal.col(col).cast<double>() - o.desired_goal.col(col).cast<double>()).norm();
}

GrpcEnvConfig fastRecovery(std::vector<std::string> servers, int n, std::uint64_t seed) {
  GrpcEnvConfig c;
  c.servers = std::move(servers);
  c.num_envs = n;
  c.seed = seed;
  c.deadlines.call = 20s;
  c.deadlines.create = 20s;
  c.reconnect.initial_backoff = 20ms;
  c.reconnect.max_backoff = 200ms;
  c.reconnect.failover_after = 400ms;
  c.reconnect.give_up_after = 30s;
  return c;
}

}  // namespace reach::agent::test
