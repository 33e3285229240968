#pragma once

// Hand-built scenes for tests: a straight road along +x with two lanes in
// the driving direction (route) and one oncoming lane, optional junction.
//
//   y = 8.75  ───────────── oncoming lane e2_0 (centre y = 7.0, -x)
//   y = 5.25  ───────────── lane e1_1 (centre 3.5)
//   y = 1.75  - - - - - - - lane e1_0 (centre 0, the ego's)
//   y = -1.75 ─────────────
//
// The route centerline is y = 0. Ego at the origin heading +x.

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/scene.h"

namespace gtrs::testing {

inline core::Polygon Rect(double x0, double y0, double x1, double y1) {
  return core::Polygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
}

// A trajectory of `n` poses at `interval` from a position function of time.
inline core::Trajectory TrajectoryFrom(const std::function<core::Vec2(double)>& pos, int n = 40,
                                       double interval = 0.1) {
  core::Trajectory t;
  t.interval = interval;
  for (int k = 1; k <= n; ++k) {
    const double time = k * interval;
    const core::Vec2 p = pos(time);
    const core::Vec2 q = pos(time + 1e-3), r = pos(time - 1e-3);
    double heading = std::atan2(q.y - r.y, q.x - r.x);
    if (std::hypot(q.x - r.x, q.y - r.y) < 1e-9) heading = 0.0;
    t.poses.push_back({p.x, p.y, heading});
  }
  return t;
}

// Constant acceleration along x from speed v (clamped at standstill).
inline core::Trajectory StraightTrajectory(double v, double a = 0.0, double y = 0.0, int n = 40,
                                           double interval = 0.1) {
  return TrajectoryFrom(
      [=](double t) {
        double tt = t;
        if (a < 0.0 && v + a * t < 0.0) tt = -v / a;
        return core::Vec2{v * tt + 0.5 * a * tt * tt, y};
      },
      n, interval);
}

// Smooth lateral move of `dy` metres over `duration` seconds at speed v.
inline core::Trajectory LaneChangeTrajectory(double v, double dy, double duration,
                                             double start = 0.0) {
  return TrajectoryFrom([=](double t) {
    const double s = std::clamp((t - start) / duration, 0.0, 1.0);
    return core::Vec2{v * t, dy * (s * s * (3.0 - 2.0 * s))};
  });
}

struct SceneBuilder {
  core::Scene scene;

  explicit SceneBuilder(double ego_speed = 10.0) {
    scene.token = "test-scene";
    scene.kind = core::SceneKind::kOriginal;
    scene.ego.vx = ego_speed;
    core::Map& m = scene.map;
    m.roadblocks.push_back({"e1", false, Rect(-100, -1.75, 300, 5.25)});
    m.roadblocks.push_back({"e2", false, Rect(-100, 5.25, 300, 8.75)});
    core::Lane l0{"e1_0", "e1", false, Rect(-100, -1.75, 300, 1.75), {{-100, 0}, {300, 0}},
                  13.9,   {}};
    core::Lane l1{"e1_1", "e1", false, Rect(-100, 1.75, 300, 5.25), {{-100, 3.5}, {300, 3.5}},
                  13.9,   {}};
    core::Lane l2{"e2_0", "e2", false, Rect(-100, 5.25, 300, 8.75), {{300, 7}, {-100, 7}},
                  13.9,   {}};
    m.lanes = {l0, l1, l2};
    scene.route.roadblocks = {"e1"};
    for (int x = -100; x <= 300; x += 2) scene.route.centerline.push_back({double(x), 0.0, 0.0});
    scene.pdm_closed = StraightTrajectory(ego_speed);
    scene.human = StraightTrajectory(ego_speed, 0.0, 0.0, 8, 0.5);
  }

  // A junction over x in [x0, x1]: the roadblocks stop at x0 and resume at
  // x1; an intersection polygon and a straight route connector "j_c0"
  // (roadblock "j_c") plus a left-turn connector "j_c1" fill the gap.
  SceneBuilder& WithJunction(double x0, double x1) {
    core::Map& m = scene.map;
    m.roadblocks.clear();
    m.lanes.clear();
    m.roadblocks.push_back({"e1", false, Rect(-100, -1.75, x0, 5.25)});
    m.roadblocks.push_back({"e2", false, Rect(-100, 5.25, x0, 8.75)});
    m.roadblocks.push_back({"e3", false, Rect(x1, -1.75, 300, 5.25)});
    m.roadblocks.push_back({"j_c", true, Rect(x0, -1.75, x1, 5.25)});
    m.lanes.push_back(
        {"e1_0", "e1", false, Rect(-100, -1.75, x0, 1.75), {{-100, 0}, {x0, 0}}, 13.9, {"j_c0"}});
    m.lanes.push_back(
        {"e1_1", "e1", false, Rect(-100, 1.75, x0, 5.25), {{-100, 3.5}, {x0, 3.5}}, 13.9, {}});
    m.lanes.push_back(
        {"e2_0", "e2", false, Rect(-100, 5.25, x0, 8.75), {{x0, 7}, {-100, 7}}, 13.9, {}});
    m.lanes.push_back(
        {"e3_0", "e3", false, Rect(x1, -1.75, 300, 1.75), {{x1, 0}, {300, 0}}, 13.9, {}});
    m.lanes.push_back(
        {"j_c0", "j_c", true, Rect(x0, -1.75, x1, 1.75), {{x0, 0}, {x1, 0}}, 13.9, {"e3_0"}});
    // Left turn: leaves the mouth of the junction and bends to +y.
    m.lanes.push_back(
        {"j_c1",
         "j_c",
         true,
         core::Polygon({{x0, -1.75}, {x0 + 6, -1.75}, {x0 + 9, 12}, {x0 + 5.5, 12}, {x0, 1.75}}),
         {{x0, 0}, {x0 + 7, 12}},
         13.9,
         {}});
    m.intersections.push_back({"j", Rect(x0, -1.75, x1, 12)});
    scene.route.roadblocks = {"e1", "j_c", "e3"};
    return *this;
  }

  SceneBuilder& AddObject(const std::string& id, core::ObjectType type, double x, double y,
                          double heading, double vx, double vy = 0.0, double length = 4.5,
                          double width = 1.8, double t_end = 4.0) {
    core::SceneObject o;
    o.id = id;
    o.type = type;
    o.length = length;
    o.width = width;
    for (double t = 0.0; t <= t_end + 1e-9; t += 0.5)
      o.states.push_back({t, {x + vx * t, y + vy * t, heading}, vx, vy});
    scene.objects.push_back(o);
    return *this;
  }

  SceneBuilder& AddLight(const std::string& lane, core::LightState state) {
    core::TrafficLight l;
    l.lane = lane;
    for (double t = 0.0; t <= 4.0 + 1e-9; t += 0.5) l.states.push_back({t, state});
    scene.traffic_lights.push_back(l);
    return *this;
  }

  // History at 2 Hz, t = -1.5 ... 0, at constant speed v with acceleration a.
  SceneBuilder& WithHistory(double v, double ax = 0.0) {
    scene.history.clear();
    for (double t = -1.5; t <= 1e-9; t += 0.5) {
      const double vt = v + ax * t;
      scene.history.push_back({t, {v * t + 0.5 * ax * t * t, 0.0, 0.0}, vt, 0.0, ax, 0.0});
    }
    return *this;
  }

  SceneBuilder& Candidates(const std::vector<core::Trajectory>& trajs) {
    scene.candidates = {};
    scene.candidates.interval = trajs.at(0).interval;
    scene.candidates.num_poses = static_cast<int>(trajs[0].poses.size());
    for (const auto& t : trajs)
      scene.candidates.poses.insert(scene.candidates.poses.end(), t.poses.begin(), t.poses.end());
    return *this;
  }
};

}  // namespace gtrs::testing
