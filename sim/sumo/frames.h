#pragma once

// SUMO's conventions and ours (DESIGN.md: converted here and nowhere else).
// SUMO: vehicle position = front-bumper centre, angle in navigation degrees
// (0 = north, clockwise); persons: position = centre. Ours: heading in
// radians counter-clockwise from +x (east); vehicles by box centre, the ego
// by rear axle.

#include <cmath>
#include <numbers>

#include "core/geometry.h"

namespace gtrs::sim::internal {

// nuPlan's Chrysler Pacifica (core::VehicleParams): SUMO length is bumper to
// bumper.
inline constexpr double kEgoLengthM = 5.176;
inline constexpr double kEgoWidthM = 2.297;
inline constexpr double kEgoFrontLengthM = 4.049;  // rear axle to front bumper

inline double NaviDegreesToYaw(double degrees) {
  return core::NormalizeAngle(0.5 * std::numbers::pi - degrees * (std::numbers::pi / 180.0));
}

// In [0, 360).
inline double YawToNaviDegrees(double yaw) {
  double d = std::fmod(90.0 - yaw * (180.0 / std::numbers::pi), 360.0);
  if (d < 0.0) d += 360.0;
  if (d >= 360.0) d -= 360.0;
  return d;
}

// A point `back_m` behind `front` along heading `yaw` (box centre: half the
// length; the ego's rear axle: its front length).
inline core::Vec2 Behind(core::Vec2 front, double yaw, double back_m) {
  return {front.x - back_m * std::cos(yaw), front.y - back_m * std::sin(yaw)};
}

// Rear axle to front bumper for an ego `length_m` long: the Pacifica's
// exactly, other lengths scaled by the Pacifica's ratio (rear overhang
// 1.127 m of 5.176 m).
inline double EgoFrontLength(double length_m) {
  if (length_m == kEgoLengthM) return kEgoFrontLengthM;
  return length_m * (kEgoFrontLengthM / kEgoLengthM);
}

}  // namespace gtrs::sim::internal
