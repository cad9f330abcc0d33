#pragma once
// Settings and counters of GrpcVecEnv; plain data, no gRPC.
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "reach/rl/reward.h"

namespace reach::agent {

using Target = std::array<double, 3>;  // world x, y, z (z is set by the server's table)

struct ReconnectPolicy {
  std::chrono::milliseconds initial_backoff{50};
  std::chrono::milliseconds max_backoff{1000};
  // A server that stays unreachable this long loses its environments to the other servers
  // (when there are any that still answer).
  std::chrono::milliseconds failover_after{5000};
  // No server answered for this long: the env throws.
  std::chrono::milliseconds give_up_after{30000};
};

struct GrpcEnvConfig {
  std::vector<std::string> servers;  // "host:port"; sessions are spread round robin
  int num_envs = 1;
  std::string action_space = "A3";
  // Steps per episode; an episode terminates early on success.
  int max_tries = 1;
  rl::RewardFunction reward;
  // whole_table, half_table or fixed.
  std::string target_mode = "whole_table";
  bool physical_cylinder = false;
  double physics_rate_hz = 0.0;  // 0: the server's default
  double sim_timeout_s = 0.0;    // simulated seconds per execute; 0: the server's default
  std::uint64_t seed = 0;
  int deadline_ms = 30000;  // per call
  ReconnectPolicy reconnect;
  // The env draws every target itself (from the seed, with the rule of target_mode) and
  // resets with explicit targets. Then a reset needs no answer from the server: it is sent
  // together with the next execute (one round trip per one-step episode).
  bool client_targets = false;
  bool fold_resets = true;  // only has an effect with client_targets
  // Reconnects, fail-overs and similar events; called on the stepping thread.
  std::function<void(const std::string&)> log;
};

struct GrpcEnvStats {
  std::uint64_t round_trips = 0;  // BatchStep calls (one per server per reset/step)
  std::uint64_t steps = 0;
  std::uint64_t resets = 0;         // environment resets requested
  std::uint64_t folded_resets = 0;  // resets sent with the next execute
  std::uint64_t reconnects = 0;
  std::uint64_t failovers = 0;  // servers given up, their sessions moved
  std::uint64_t sessions_created = 0;
  std::uint64_t dropped_episodes = 0;
  std::uint64_t reset_mismatches = 0;  // folded reset whose observation was not predicted
};

}  // namespace reach::agent
