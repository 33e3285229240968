#pragma once

// A deterministic stand-in for SUMO in tests: the straight road of
// tests/support/scene_builder.h, cars at constant speed in their lanes
// (a car stops behind a slower or stopped car ahead), the expert ego at
// constant speed in lane e1_0, in-memory checkpoints.

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "sim/world.h"
#include "tests/support/scene_builder.h"

namespace gtrs::testing {

class FakeWorld : public sim::World {
 public:
  struct Car {
    std::string id;
    double x, y, v;
  };
  struct State {
    double time = 0.0;
    core::Pose2 ego{0.0, 0.0, 0.0};
    double ego_v = 10.0;
    bool external = false;
    core::Pose2 next_pose;
    double next_v = 0.0;
    std::vector<Car> cars;
  };

  explicit FakeWorld(State start) : s_(std::move(start)) { map_ = SceneBuilder(10.0).scene.map; }

  double time_s() const override { return s_.time; }
  void Step() override {
    s_.time += sim::kStepS;
    if (s_.external) {
      s_.ego = s_.next_pose;
      s_.ego_v = s_.next_v;
    } else {
      s_.ego.x += s_.ego_v * sim::kStepS * std::cos(s_.ego.heading);
      s_.ego.y += s_.ego_v * sim::kStepS * std::sin(s_.ego.heading);
    }
    for (Car& c : s_.cars) {
      // Reactive: a car behind the ego in its lane keeps a 8 m gap.
      if (std::abs(c.y - s_.ego.y) < 1.5 && c.x < s_.ego.x && s_.ego.x - c.x < 8.0)
        c.v = std::min(c.v, s_.ego_v);
      c.x += c.v * sim::kStepS;
    }
  }
  void SetEgoExternal(const core::Pose2& p, double v) override {
    s_.external = true;
    s_.next_pose = p;
    s_.next_v = v;
  }
  void SetEgoExpert() override { s_.external = false; }
  sim::Snapshot Observe() const override {
    sim::Snapshot snap;
    snap.time_s = s_.time;
    snap.ego.rear_axle = s_.ego;
    snap.ego.vx = s_.ego_v;
    snap.ego.edge = "e1";
    for (const Car& c : s_.cars)
      snap.objects.push_back(
          {c.id, core::ObjectType::kVehicle, 4.5, 1.8, {c.x, c.y, 0.0}, c.v, 0.0});
    return snap;
  }
  core::Map MapNear(core::Vec2, double) const override { return map_; }
  std::vector<std::string> EgoRouteRoadblocks() const override { return {"e1"}; }
  void SaveState(const std::string& path) override { saved_[path] = s_; }
  void LoadState(const std::string& path) override { s_ = saved_.at(path); }

 private:
  State s_;
  core::Map map_;
  static inline std::map<std::string, State> saved_;
};

}  // namespace gtrs::testing
