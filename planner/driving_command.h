#pragma once

// NAVSIM's high-level driving command, which end-to-end planners take with
// the ego status: where the route goes next. Derived from the scene's route
// centerline: the route point 40 m ahead of the ego (along the route), in
// the ego frame, more than 4 m to the left is "left", to the right "right",
// else "straight"; no centerline (or nothing ahead) is "unknown".

#include "core/scene.h"

namespace gtrs::planner {

enum class DrivingCommand { kLeft = 0, kStraight = 1, kRight = 2, kUnknown = 3 };
const char* DrivingCommandName(DrivingCommand c);

inline constexpr double kCommandLookaheadM = 40.0, kCommandLateralM = 4.0;
DrivingCommand CommandFromRoute(const core::Scene& scene);

}  // namespace gtrs::planner
