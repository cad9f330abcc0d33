#pragma once
// The flat 12-value observation of the paper: end effector xyz, target xyz, q1..q6.
// Goal-env view: achieved goal = [0, 3), desired goal = [3, 6).
#include <array>
#include <string_view>

namespace reach {

inline constexpr int kObservationSize = 12;
inline constexpr int kAchievedGoalOffset = 0;
inline constexpr int kDesiredGoalOffset = 3;
inline constexpr int kJointOffset = 6;
inline constexpr int kGoalSize = 3;

inline constexpr std::array<std::string_view, kObservationSize> kObservationLayout = {
    "ee_x", "ee_y", "ee_z", "target_x", "target_y", "target_z", "q1", "q2", "q3", "q4", "q5", "q6"};

}  // namespace reach
