#pragma once
// Settings and counters of GrpcVecEnv; plain data, no gRPC.
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "reach/agent/server_names.h"
#include "reach/common/rpc_security.h"
#include "reach/common/trajectory.h"
#include "reach/rl/reward.h"

namespace reach::agent {

using Target = std::array<double, 3>;  // world x, y, z (z is set by the server's table)

// The circle around the robot base where the scene spawns no target (Spec.table).
struct BaseExclusion {
  double x = 0.0, y = 0.0, radius = 0.0;
};

struct ReconnectPolicy {
  std::chrono::milliseconds initial_backoff{50};
  std::chrono::milliseconds max_backoff{1000};
  // A server that stays unreachable this long loses its environments to the other servers
  // (when there are any that still answer).
  std::chrono::milliseconds failover_after{5000};
  // No server answered for this long: the env throws.
  std::chrono::milliseconds give_up_after{30000};
  // While recovering, dns:/// names are resolved again at most this often, so that
  // replicas that appeared since (replacement pods, scale-up) can take the sessions.
  std::chrono::milliseconds resolve_every{1000};
};

// Deadlines per call. A call that misses its deadline counts as a failed server (reconnect,
// then fail-over), so a hung server costs at most one deadline plus the recovery.
struct CallDeadlines {
  // BatchStep (reset and step), GetSpec, CloseSession. A step of 256 sessions that all run
  // to the scene's settling timeout takes about 2 s on 2 cores; 10 s leaves room for a
  // loaded machine.
  std::chrono::milliseconds call{10000};
  // CreateSession: the first call on a connection also pays for the (TLS) handshake.
  std::chrono::milliseconds create{30000};
};

// The sessions' appearance randomisation (SessionOptions.appearance); preset none leaves
// the option unset, so the frames are those of a server without randomisation.
struct AppearanceRequest {
  std::string preset = "none";  // none | mild | strong
  bool redraw_per_reset = false;
  bool hide_camera_perturbation = false;
  bool randomised() const { return preset != "none"; }
};

struct GrpcEnvConfig {
  // "host:port" as given, or dns:///NAME:PORT for one server per address of NAME
  // (server_names.h); sessions are spread round robin over the resulting servers.
  std::vector<std::string> servers;
  // How dns:/// names resolve; empty: the system resolver (resolveSystem). Tests set it.
  NameResolver resolve;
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
  CallDeadlines deadlines;
  ReconnectPolicy reconnect;
  // TLS and token for every server (empty: plaintext, no token).
  rpc::ClientSecurity security;
  // An execute that surely ends its episode (the last try) also resets the session for
  // the next one (BatchItem.reset_after), so the caller's reset of exactly those envs
  // needs no call: one round trip per one-step episode. The server draws the target from
  // the episode seed the env derives from (seed, env index, episode count); the caller's
  // reset seeds are not used for such a folded reset. false: every reset is a call of its
  // own and takes the caller's seeds (evaluation on given seeds).
  bool fold_resets = true;
  // Every reset also brings the new episode's top-view camera frame (BatchItem.camera, raw
  // RGB), for agents that take the target from the image (GrpcVecEnv::frame).
  bool frames = false;
  // With frames and without fold_resets: every reset also brings the new episode's frame
  // without the target (one more call per reset, same look: GrpcVecEnv::episodeBackground).
  // Under an appearance the scene changes per episode (clutter, noise), so one background
  // taken at start-up no longer matches the episode's frame.
  bool episode_backgrounds = false;
  AppearanceRequest appearance;
  // > 0: every step also brings the movement sampled at this rate of simulated time
  // (ExecuteRequest.trajectory_rate_hz; GrpcVecEnv::trajectory). For watching, not training.
  double trajectory_rate_hz = 0.0;
  // Reconnects, fail-overs and similar events; called on the stepping thread.
  std::function<void(const std::string&)> log;
};

struct GrpcEnvStats {
  std::uint64_t round_trips = 0;  // BatchStep calls (one per server per reset/step)
  std::uint64_t steps = 0;
  std::uint64_t resets = 0;         // environment resets requested
  std::uint64_t folded_resets = 0;  // resets answered from a step's reset_after
  std::uint64_t reconnects = 0;
  std::uint64_t failovers = 0;  // servers given up, their sessions moved
  std::uint64_t sessions_created = 0;
  std::uint64_t dropped_episodes = 0;
};

}  // namespace reach::agent
