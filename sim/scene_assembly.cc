#include "sim/scene_assembly.h"

#include <cmath>
#include <map>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "core/error.h"

namespace gtrs::sim {

namespace {

constexpr int kHorizon = core::kHorizonSteps;  // 40 steps of 0.1 s

core::Pose2 ToEgoFrame(const core::Pose2& origin, const core::Pose2& p) {
  const double c = std::cos(origin.heading), s = std::sin(origin.heading);
  const double dx = p.x - origin.x, dy = p.y - origin.y;
  return {c * dx + s * dy, -s * dx + c * dy, core::NormalizeAngle(p.heading - origin.heading)};
}

}  // namespace

core::Trajectory EgoFuture(const std::vector<Snapshot>& timeline, int now) {
  if (now < 0 || now + kHorizon >= static_cast<int>(timeline.size()))
    throw core::ProgrammerError("EgoFuture: the timeline needs 4 s after now");
  core::Trajectory t;
  t.interval = 0.5;
  const core::Pose2& origin = timeline[now].ego.rear_axle;
  for (int k = 1; k <= 8; ++k)
    t.poses.push_back(ToEgoFrame(origin, timeline[now + 5 * k].ego.rear_axle));
  return t;
}

core::Scene AssembleScene(const SceneSpec& spec, const std::vector<Snapshot>& timeline, int now,
                          const core::Map& map, const std::vector<std::string>& route_roadblocks) {
  if (now < 0 || now + kHorizon >= static_cast<int>(timeline.size()))
    throw core::ProgrammerError("AssembleScene: the timeline needs 4 s after now");
  core::Scene scene;
  scene.token = spec.token;
  scene.kind = spec.kind;
  const Snapshot& cur = timeline[now];
  scene.ego.pose = cur.ego.rear_axle;
  scene.ego.vx = cur.ego.vx;
  scene.ego.vy = cur.ego.vy;
  scene.ego.ax = cur.ego.ax;
  scene.ego.ay = cur.ego.ay;

  if (spec.with_history && now >= 15) {
    for (int k = -15; k <= 0; k += 5) {
      const EgoSnapshot& e = timeline[now + k].ego;
      scene.history.push_back({k * 0.1, e.rear_axle, e.vx, e.vy, e.ax, e.ay});
    }
  }

  scene.map = map;
  std::unordered_set<std::string> blocks;
  for (const core::Roadblock& r : map.roadblocks) blocks.insert(r.id);
  for (const std::string& r : route_roadblocks)
    if (blocks.count(r)) scene.route.roadblocks.push_back(r);

  // Objects over the horizon, in order of first appearance.
  std::unordered_map<std::string, size_t> index;
  for (int k = 0; k <= kHorizon; ++k) {
    for (const ObjectSnapshot& o : timeline[now + k].objects) {
      auto [it, inserted] = index.emplace(o.id, scene.objects.size());
      if (inserted) {
        core::SceneObject so;
        so.id = o.id;
        so.type = o.type;
        so.length = o.length;
        so.width = o.width;
        scene.objects.push_back(std::move(so));
      }
      scene.objects[it->second].states.push_back({k * 0.1, o.center, o.vx, o.vy});
    }
  }
  // Reach: the map radius plus the ego's travel over the horizon at its
  // current speed; an object's own motion is in its recorded states, and its
  // box may reach half its diagonal beyond its centre.
  const double reach_m =
      spec.map_radius_m + kHorizon * core::kSceneDt * std::hypot(cur.ego.vx, cur.ego.vy);
  const core::Vec2 ego_xy{cur.ego.rear_axle.x, cur.ego.rear_axle.y};
  const auto within_reach = [&](const core::SceneObject& o) {
    const double half_diag = 0.5 * std::hypot(o.length, o.width);
    for (const core::ObjectState& st : o.states)
      if (std::hypot(st.pose.x - ego_xy.x, st.pose.y - ego_xy.y) - half_diag <= reach_m)
        return true;
    return false;
  };
  std::vector<core::SceneObject> kept;
  for (core::SceneObject& o : scene.objects)
    if ((o.states.size() >= 2 || o.type == core::ObjectType::kStatic) && within_reach(o))
      kept.push_back(std::move(o));
  scene.objects = std::move(kept);

  // Lights: an entry where a connector's state changes.
  std::unordered_set<std::string> connectors;
  for (const core::Lane& l : map.lanes)
    if (l.connector) connectors.insert(l.id);
  std::map<std::string, core::TrafficLight> lights;
  for (int k = 0; k <= kHorizon; ++k) {
    for (const LightSnapshot& l : timeline[now + k].lights) {
      if (!connectors.count(l.connector)) continue;
      core::TrafficLight& tl = lights[l.connector];
      tl.lane = l.connector;
      if (tl.states.empty() || tl.states.back().state != l.state)
        tl.states.push_back({k * 0.1, l.state});
    }
  }
  for (auto& [id, tl] : lights) scene.traffic_lights.push_back(std::move(tl));

  if (spec.with_human) scene.human = EgoFuture(timeline, now);
  return scene;
}

}  // namespace gtrs::sim

namespace gtrs::sim {

core::Scene PlanningScene(const SceneSpec& spec, const Snapshot& now, const core::Map& map,
                          const std::vector<std::string>& route_roadblocks) {
  // A timeline of the same instant: every object keeps its current state.
  std::vector<Snapshot> still(core::kHorizonSteps + 1, now);
  SceneSpec s = spec;
  s.with_history = false;
  s.with_human = false;
  core::Scene scene = AssembleScene(s, still, 0, map, route_roadblocks);
  for (core::SceneObject& o : scene.objects) o.states.resize(1);
  for (core::TrafficLight& l : scene.traffic_lights) l.states.resize(1);
  return scene;
}

}  // namespace gtrs::sim
