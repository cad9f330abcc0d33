#pragma once
// Environments on reach-server sessions (GrpcVecEnv), spread over the given servers.
#include <string>
#include <vector>

#include "reach/agent/env_provider.h"
#include "reach/common/rpc_security.h"

namespace reach::agent {

class ReachEnvProvider final : public EnvProvider {
 public:
  explicit ReachEnvProvider(std::vector<std::string> servers, rpc::ClientSecurity security = {})
      : servers_(std::move(servers)), security_(std::move(security)) {}
  std::unique_ptr<rl::VecGoalEnv> makeEnv(const ExperimentConfig& c, const EnvRequest& r) override;
  TargetedEnv makeTargetedEnv(const ExperimentConfig& c, const EnvRequest& r) override;
  int goalOffsetInObs() const override;

 private:
  std::vector<std::string> servers_;
  rpc::ClientSecurity security_;  // TLS files and token, the same for every server
};

}  // namespace reach::agent
