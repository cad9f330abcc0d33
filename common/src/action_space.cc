#include "reach/common/action_space.h"

#include <algorithm>
#include <cctype>
#include <numbers>
#include <stdexcept>

namespace reach {
namespace {
constexpr double kPi = std::numbers::pi;
}

std::vector<int> ActionSpace::activeJoints() const {
  std::vector<int> active;
  for (int j = 0; j < kArmJoints; ++j)
    if (high[j] > low[j]) active.push_back(j);
  return active;
}

int ActionSpace::activeDims() const {
  int n = 0;
  for (int j = 0; j < kArmJoints; ++j) n += high[j] > low[j];
  return n;
}

void ActionSpace::toJointTargets(std::span<const double> normalised,
                                 std::span<double> targets) const {
  if (targets.size() != kArmJoints) throw std::invalid_argument("toJointTargets: need 6 targets");
  int k = 0;
  for (int j = 0; j < kArmJoints; ++j) {
    if (high[j] > low[j]) {
      if (k >= static_cast<int>(normalised.size()))
        throw std::invalid_argument("toJointTargets: too few action values for " + name);
      const double a = std::clamp(normalised[k++], -1.0, 1.0);
      targets[j] = low[j] + 0.5 * (a + 1.0) * (high[j] - low[j]);
    } else {
      targets[j] = low[j];
    }
  }
  if (k != static_cast<int>(normalised.size()))
    throw std::invalid_argument("toJointTargets: too many action values for " + name);
}

void ActionSpace::toNormalised(std::span<const double> targets,
                               std::span<double> normalised) const {
  int k = 0;
  for (int j = 0; j < kArmJoints; ++j) {
    if (!(high[j] > low[j])) continue;
    const double t = std::clamp(targets[j], low[j], high[j]);
    normalised[k++] = 2.0 * (t - low[j]) / (high[j] - low[j]) - 1.0;
  }
}

const std::vector<ActionSpace>& namedActionSpaces() {
  static const std::vector<ActionSpace> spaces = {
      {"A1", "joints 1-3", {-kPi / 2, -kPi / 2, 0, 0, 0, 0}, {kPi / 2, 0, kPi, 0, 0, 0}},
      // The paper prints 0 for joint 5's upper bound; its code uses pi/2 (see facts).
      {"A2",
       "joints 1-3 and 5",
       {-kPi / 2, -2 * kPi / 3, 0, 0, 0, 0},
       {kPi / 2, 0, 3 * kPi / 4, 0, kPi / 2, 0}},
      {"A3",
       "all six joints",
       {-kPi / 2, -2 * kPi / 3, 0, -kPi / 2, 0, -kPi},
       {kPi / 2, 0, 3 * kPi / 4, kPi / 2, kPi / 2, kPi}},
  };
  return spaces;
}

std::optional<ActionSpace> findActionSpace(std::string_view name) {
  auto lower = [](std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
  };
  for (const auto& s : namedActionSpaces())
    if (lower(s.name) == lower(name)) return s;
  return std::nullopt;
}

}  // namespace reach
