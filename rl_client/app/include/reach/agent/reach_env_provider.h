#pragma once
// Environments on reach-server sessions (GrpcVecEnv), spread over the given servers.
#include <string>
#include <vector>

#include "reach/agent/env_provider.h"

namespace reach::agent {

class ReachEnvProvider final : public EnvProvider {
 public:
  explicit ReachEnvProvider(std::vector<std::string> servers) : servers_(std::move(servers)) {}
  std::unique_ptr<rl::VecGoalEnv> makeEnv(const ExperimentConfig& c, const EnvRequest& r) override;
  TargetedEnv makeTargetedEnv(const ExperimentConfig& c, const EnvRequest& r) override;
  int goalOffsetInObs() const override;

 private:
  std::vector<std::string> servers_;
};

}  // namespace reach::agent
