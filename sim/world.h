#pragma once

// The simulator seen by the harness: one traffic world that steps at 0.1 s,
// whose ego is driven either by the simulator's own driver (the expert) or
// externally (placed at the pose a planner's tracked plan reached). All
// values are SI, global frame, x east, y north, heading counter-clockwise
// from +x; vehicle poses are box centres except the ego's rear axle. The
// SUMO backend (sim/sumo/) converts SUMO's front-bumper positions and
// compass degrees; nothing else sees SUMO types.

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/scene.h"

namespace gtrs::sim {

inline constexpr double kStepS = 0.1;

struct EgoSnapshot {
  core::Pose2 rear_axle;
  double vx = 0.0, vy = 0.0;  // rear axle, ego frame
  double ax = 0.0, ay = 0.0;
  std::string edge;  // current SUMO edge and lane
  int lane_index = 0;
};

struct ObjectSnapshot {
  std::string id;
  core::ObjectType type = core::ObjectType::kVehicle;
  double length = 0.0, width = 0.0;
  core::Pose2 center;         // box centre
  double vx = 0.0, vy = 0.0;  // global frame
};

struct LightSnapshot {
  std::string connector;  // lane connector id (SUMO internal lane)
  core::LightState state = core::LightState::kUnknown;
};

struct Snapshot {
  double time_s = 0.0;
  EgoSnapshot ego;
  std::vector<ObjectSnapshot> objects;  // every other road user and static object
  std::vector<LightSnapshot> lights;    // every controlled link's via lane
};

class World {
 public:
  virtual ~World() = default;

  virtual double time_s() const = 0;
  // Advances 0.1 s.
  virtual void Step() = 0;
  // From the next Step on, the ego sits where the caller puts it: `rear_axle`
  // pose and speed, applied before traffic moves (other drivers react to it).
  virtual void SetEgoExternal(const core::Pose2& rear_axle, double speed_mps) = 0;
  // Hands the ego back to the simulator's driver.
  virtual void SetEgoExpert() = 0;
  virtual Snapshot Observe() const = 0;
  // Lanes (connectors: internal junction lanes), roadblocks (edges,
  // internal edges as connector roadblocks), intersections (junction
  // shapes, grown to cover their connectors) within `radius_m` of `center`.
  virtual core::Map MapNear(core::Vec2 center, double radius_m) const = 0;
  // The ego's route as roadblocks: its edges from the current one on, with
  // the connector roadblocks between consecutive edges.
  virtual std::vector<std::string> EgoRouteRoadblocks() const = 0;
  // Whole-simulation checkpoints (SUMO saveState / loadState).
  virtual void SaveState(const std::string& path) = 0;
  virtual void LoadState(const std::string& path) = 0;
};

// What a backend's cache of handover states holds for a scenario: its
// simulator state at t0, saved once and loaded by every evaluation.
struct CachedStateCheck {
  enum class State { kMissing, kValid, kStale, kDamaged };
  State state = State::kMissing;
  std::string path;
  std::string reason;  // stale or damaged: what did not match
};

// A harness failure: the simulator itself failed (never a score).
class SimulatorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace gtrs::sim
