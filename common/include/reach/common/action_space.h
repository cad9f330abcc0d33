#pragma once
// The paper's named joint-target bounds (A1, A2, A3) and the map between the agent's
// normalised actions in [-1, 1] and joint targets. Shared by server (GetSpec) and trainer.
#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace reach {

inline constexpr int kArmJoints = 6;

struct ActionSpace {
  std::string name;
  std::string description;
  std::array<double, kArmJoints> low{};
  std::array<double, kArmJoints> high{};

  // Joints with low < high; the others are held at low.
  std::vector<int> activeJoints() const;
  int activeDims() const;  // activeJoints().size(), without allocating (called per step)
  // a[i] in [-1, 1] for each active joint, in order -> six joint targets.
  void toJointTargets(std::span<const double> normalised, std::span<double> targets) const;
  // Inverse of toJointTargets on the active joints (values outside the bounds are clamped).
  void toNormalised(std::span<const double> targets, std::span<double> normalised) const;
};

// A1 (joints 1-3), A2 (joints 1-3 and 5), A3 (all six), as in the facts.
const std::vector<ActionSpace>& namedActionSpaces();
// nullopt for an unknown name; names are case-insensitive.
std::optional<ActionSpace> findActionSpace(std::string_view name);

}  // namespace reach
