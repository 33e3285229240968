#pragma once

// The scene model of `epdms-scene/1` (see docs/scene-format.md): everything
// needed to score candidate trajectories without a simulator.

#include <optional>
#include <string>
#include <vector>

#include "core/geometry.h"

namespace gtrs::core {

inline constexpr const char* kSceneFormat = "epdms-scene/1";
inline constexpr double kSceneDt = 0.1;   // s, the scoring grid
inline constexpr int kHorizonSteps = 40;  // 41 states, t = 0 ... 4.0 s
inline constexpr double kHorizonS = 4.0;

// nuPlan's Chrysler Pacifica, the NAVSIM ego.
struct VehicleParams {
  double width = 2.297;
  double front_length = 4.049;  // rear axle to front bumper
  double rear_length = 1.127;   // rear axle to rear bumper
  double wheel_base = 3.089;

  double half_length() const { return 0.5 * (front_length + rear_length); }
  double half_width() const { return 0.5 * width; }
  // Box centre ahead of the rear axle (1.461 m for the Pacifica).
  double rear_axle_to_center() const { return 0.5 * (front_length - rear_length); }
};

// Ego at t = 0. Velocity and acceleration: rear axle, ego frame.
struct EgoState {
  Pose2 pose;  // rear axle, global
  double vx = 0.0, vy = 0.0, ax = 0.0, ay = 0.0;
  double steering_angle = 0.0;
  VehicleParams vehicle;
};

struct HistoryState {
  double t = 0.0;  // s, <= 0
  Pose2 pose;      // rear axle, global
  double vx = 0.0, vy = 0.0, ax = 0.0, ay = 0.0;
};

struct Lane {
  std::string id;
  std::string roadblock;
  bool connector = false;
  Polygon polygon;
  std::vector<Vec2> centerline;
  std::optional<double> speed_limit_mps;
  std::vector<std::string> successors;
};

struct Roadblock {
  std::string id;
  bool connector = false;
  Polygon polygon;
};

struct Area {
  std::string id;
  Polygon polygon;
};

struct Map {
  std::vector<Lane> lanes;
  std::vector<Roadblock> roadblocks;
  std::vector<Area> intersections;
  std::vector<Area> carparks;
  std::vector<Area> drivable_areas;
  // Pedestrian crossings; drawn by the renderer, ignored by the metrics.
  std::vector<Area> crosswalks;
};

struct Route {
  std::vector<std::string> roadblocks;
  std::vector<Pose2> centerline;  // empty when the scene gives none
};

enum class ObjectType { kVehicle, kPedestrian, kBicycle, kStatic };
const char* ObjectTypeName(ObjectType type);
// Vehicles, pedestrians and bicycles are agents; static objects are not.
inline bool IsAgent(ObjectType type) { return type != ObjectType::kStatic; }

struct ObjectState {
  double t = 0.0;
  Pose2 pose;                 // box centre, global
  double vx = 0.0, vy = 0.0;  // global frame, m/s
};

struct SceneObject {
  std::string id;
  ObjectType type = ObjectType::kVehicle;
  double length = 0.0, width = 0.0;
  std::vector<ObjectState> states;  // increasing t
};

enum class LightState { kRed, kYellow, kGreen, kUnknown };
const char* LightStateName(LightState state);

struct TrafficLight {
  std::string lane;  // a lane connector id
  struct Entry {
    double t = 0.0;
    LightState state = LightState::kUnknown;
  };
  std::vector<Entry> states;  // increasing t; a state holds until the next
};

// One trajectory in the ego frame at t = 0, t = interval ... 4.0 s.
struct Trajectory {
  double interval = 0.1;
  std::vector<Pose2> poses;
};

// N trajectories of P poses each (ego frame), stored flat: pose (i, k) at
// poses[i * P + k].
struct CandidateSet {
  double interval = 0.1;
  int num_poses = 40;
  std::vector<Pose2> poses;
  std::vector<std::string> names;  // optional, empty or one per candidate

  int size() const { return num_poses == 0 ? 0 : static_cast<int>(poses.size()) / num_poses; }
  Trajectory Get(int i) const;
};

enum class SceneKind { kOriginal, kSynthetic };

struct Scene {
  std::string token;
  SceneKind kind = SceneKind::kOriginal;
  EgoState ego;
  std::vector<HistoryState> history;
  Map map;
  Route route;
  std::vector<SceneObject> objects;
  std::vector<TrafficLight> traffic_lights;
  CandidateSet candidates;
  std::optional<Trajectory> human;
  std::optional<Trajectory> pdm_closed;
};

}  // namespace gtrs::core
