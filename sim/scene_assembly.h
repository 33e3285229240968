#pragma once

// Turns a stretch of simulator snapshots into an `epdms-scene/1` scene: the
// ego now, its history at 2 Hz (t = -1.5 ... 0, as NAVSIM logs it), every
// object over the next 4 s at 10 Hz, light states on the map's connectors,
// and the ego's own future (the expert, the scene's "human") at 2 Hz.

#include <string>
#include <vector>

#include "core/scene.h"
#include "sim/world.h"

namespace gtrs::sim {

struct SceneSpec {
  std::string token;
  core::SceneKind kind = core::SceneKind::kOriginal;
  bool with_history = true;  // synthetic follow-ups start without one
  bool with_human = true;    // the ego's future in `timeline` is the expert's
  // Objects are kept only if they can matter within the horizon: some state
  // of theirs comes within this radius (the map's) plus the distance the
  // ego covers in 4 s at its current speed (docs/scene-format.md).
  double map_radius_m = 100.0;
};

// `timeline` holds consecutive snapshots 0.1 s apart; `now` indexes the
// scene's t = 0 and needs 40 snapshots after it. Objects seen in a single
// snapshot only are left out (the format would keep them at every step), and
// so are objects that stay farther than the spec's reach.
// Lights are kept for the map's connectors only; the route keeps the
// roadblocks the map has. Candidates are left empty.
core::Scene AssembleScene(const SceneSpec& spec, const std::vector<Snapshot>& timeline, int now,
                          const core::Map& map, const std::vector<std::string>& route_roadblocks);

// The ego's rear-axle poses of timeline[now + 5k], k = 1..8, in the ego
// frame at `now`: a trajectory of 8 poses at 0.5 s.
core::Trajectory EgoFuture(const std::vector<Snapshot>& timeline, int now);

}  // namespace gtrs::sim

namespace gtrs::sim {

// A scene for planning at one instant: objects with their single current
// state (what a planner may use), lights now, no future. Not for scoring.
core::Scene PlanningScene(const SceneSpec& spec, const Snapshot& now, const core::Map& map,
                          const std::vector<std::string>& route_roadblocks);

}  // namespace gtrs::sim
