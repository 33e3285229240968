#pragma once

// What the views show of a scene at t = 0, as plain geometry shared by the
// camera renderer and the BEV raster: road users where they are now, lane
// markings, traffic-light heads with their current colour, and roadside
// buildings. Everything here is a pure function of the scene, so the same
// snapshot always gives the same pictures.

#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/scene.h"

namespace gtrs::render {

// An object as it stands at t = 0 (its state nearest t = 0).
struct ObjectNow {
  const core::SceneObject* object = nullptr;
  core::Pose2 pose;  // box centre
};
std::vector<ObjectNow> ObjectsNow(const core::Scene& scene);

// A light's state at t = 0 (its last entry at t <= 0; unknown before any).
core::LightState LightNow(const core::TrafficLight& light);

// A painted line: solid on a roadblock's outer boundaries, dashed between
// lanes of the same roadblock (same direction). Connectors carry none.
struct Marking {
  std::vector<core::Vec2> line;
  bool dashed = false;
};
inline constexpr double kMarkingWidthM = 0.15;
inline constexpr double kDashM = 3.0, kGapM = 6.0;
std::vector<Marking> LaneMarkings(const core::Map& map);
// The painted pieces of a marking: the whole line, or its 3-m dashes.
std::vector<std::vector<core::Vec2>> MarkingPieces(const Marking& marking);

// A signal head over a controlled connector's entry, facing the traffic
// that enters it, on an arm from a roadside pole.
struct LightHead {
  core::Vec2 position;  // below the head's centre
  double facing = 0.0;  // heading of the direction the lamps shine
  core::LightState state = core::LightState::kUnknown;
  core::Vec2 pole;  // the pole's foot at the roadside
};
inline constexpr double kHeadBottomM = 4.6, kHeadHeightM = 1.0, kArmHeightM = 5.7;
std::vector<LightHead> LightHeads(const core::Scene& scene);

// A box-shaped building off the road: placed on a world-fixed grid by a
// hash of the cell (so buildings stay put as the ego moves), kept where its
// footprint is clear of every map surface and near a road.
struct Building {
  core::Vec2 center;
  double length = 0.0, width = 0.0, height = 0.0;
  uint8_t rgb[3] = {0, 0, 0};
};
std::vector<Building> Buildings(const core::Map& map, core::Vec2 ego, double radius_m);

// A 64-bit mix of a string (FNV-1a then splitmix64), for colours and seeds.
uint64_t HashString(const std::string& text);
uint64_t Mix64(uint64_t x);

}  // namespace gtrs::render
