#pragma once
// Client-side draws of the target, with the rules of the server's target modes, for seeded
// resets and for folding a reset into the next execute (the target must be known in
// advance). The spawn ranges are the original experiment's (the Spec carries only the base
// exclusion circle and the cylinder height).
#include <optional>
#include <string_view>

#include "reach/agent/grpc_env_config.h"
#include "reach/common/rng.h"

namespace reach::agent {

enum class TargetRule { kWholeTable, kHalfTable, kFixed };

std::optional<TargetRule> parseTargetRule(std::string_view name);

struct TargetSampler {
  TargetRule rule = TargetRule::kWholeTable;
  double base_x = 0.017, base_y = 0.4, base_radius = 0.2;
  double target_z = 1.12;

  Target draw(Rng& rng) const;
};

}  // namespace reach::agent
