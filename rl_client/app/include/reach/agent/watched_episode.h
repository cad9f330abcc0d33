#pragma once
// One episode of a trained agent on a target the user chose, with the movement the server
// simulated for each step, for watching it (reach-web's arm view): the agent acts exactly as
// in the evaluation (deterministic actions, refined when its config says so).
#include <vector>

#include "reach/agent/checkpoint_evaluation.h"
#include "reach/agent/env_provider.h"
#include "reach/common/trajectory.h"

namespace reach::agent {

struct WatchedEpisode {
  TargetXyz target{};    // where the server put it (z on the table)
  TargetXyz achieved{};  // where the hand ended
  double distance = 0.0;
  double threshold = 0.0;  // the agent's success radius at the end of training
  bool success = false;
  int steps = 0;
  double rate_hz = 0.0;
  // Every step's movement one after the other; t runs on over the steps.
  std::vector<TrajectoryPoint> trajectory;
};

// rate_hz: the trajectory's sampling rate (at most the physics rate).
WatchedEpisode watchEpisode(CheckpointAgent& agent, EnvProvider& envs, const TargetXyz& target,
                            double rate_hz);

}  // namespace reach::agent
