#pragma once
// What reach-web asks reach-server directly (the agents' episodes go through the RL env): the
// Spec for the 3D scene and a top-view frame of a pose. gRPC stays behind the pimpl.
#include <array>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "reach/common/rpc_security.h"
#include "reach/web/http_errors.h"

namespace reach::web {

struct TableArea {
  double min_x = 0, max_x = 0, min_y = 0, max_y = 0, surface_z = 0, target_z = 0;
  double base_x = 0, base_y = 0, base_radius = 0;
};

class SimClient {
 public:
  SimClient(std::string address, rpc::ClientSecurity security);
  ~SimClient();

  // The Spec as web/API.md's /api/spec object (fetched once, then cached).
  nlohmann::json spec();
  TableArea table();
  bool up();
  // PNG of the default top view with the target at (x, y) and the arm moved to q (as the
  // servo brings it there), on a session of reach-web's own.
  std::string topViewPng(double x, double y, const std::vector<double>& q);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reach::web
