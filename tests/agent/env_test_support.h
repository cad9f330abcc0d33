#pragma once
// What the GrpcVecEnv tests share: starting a real reach-server, per-env buffers, the
// distance check and a reconnect policy fast enough for tests.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "reach/agent/grpc_env_config.h"
#include "reach/common/child_process.h"
#include "reach/common/rng.h"
#include "reach/rl/env.h"

namespace reach::agent::test {

// REACH_SERVER_BIN with 2 threads at the given log level; env: extra "KEY=VALUE" entries.
LocalReachServer startServer(std::vector<std::string> args = {}, std::vector<std::string> env = {},
                             const std::string& log_level = "warn");

struct Buffers {
  rl::GoalObservationBatch obs;
  rl::StepBatch step;
  std::vector<std::uint8_t> all;
  std::vector<std::optional<std::uint64_t>> seeds;
  rl::MatR actions;
  explicit Buffers(const rl::VecGoalEnv& env);
  void randomActions(Rng& rng);
};

// |achieved - desired| of column col, in double.
double goalDistance(const rl::GoalObservationBatch& o, int col);

// n envs over servers: generous call deadlines, reconnects every 20-200 ms, fail-over after
// 400 ms, give up after 30 s.
GrpcEnvConfig fastRecovery(std::vector<std::string> servers, int n, std::uint64_t seed = 5);

}  // namespace reach::agent::test
