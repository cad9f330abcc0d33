#pragma once
// The arm at one instant of a movement as the server simulated it (ExecuteRequest's
// trajectory), for playing it back: plain data shared by the gRPC env and the web front end.
#include <array>
#include <vector>

namespace reach {

struct TrajectoryPoint {
  double t = 0.0;  // simulated seconds since the movement began
  std::vector<double> q;
  std::array<double, 3> end_effector{}, cylinder{}, cylinder_axis{};
};

}  // namespace reach
