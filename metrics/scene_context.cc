#include "metrics/scene_context.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "metrics/route_centerline.h"

namespace gtrs::metrics {

using core::Aabb;
using core::Polygon;
using core::Vec2;

core::Quad EgoBox(const core::VehicleParams& v, double x, double y, double heading) {
  const double d = v.rear_axle_to_center();
  return core::BoxCorners({x + d * std::cos(heading), y + d * std::sin(heading)}, heading,
                          v.half_length(), v.half_width());
}

SceneContext::SceneContext(const core::Scene& scene, const EpdmsConfig& config)
    : scene_(&scene), config_(config) {
  const core::EgoState& e = scene.ego;
  ego_box_now_ = EgoBox(e.vehicle, e.pose.x, e.pose.y, e.pose.heading);
  BuildMap();
  BuildObjects();
  BuildLights();
  BuildHistory();
}

namespace {

std::vector<Aabb> Boxes(const std::vector<Polygon>& polys) {
  std::vector<Aabb> out;
  out.reserve(polys.size());
  for (const Polygon& p : polys) out.push_back(p.box);
  return out;
}

constexpr double kIndexCellM = 8.0;
// Half a metre: most ego corners lie further than that from every edge.
constexpr double kAreaGridCellM = 0.5;
// Lane keeping's band is 1 m wide: quarter-metre cells leave a core of it
// decided by the grid.
constexpr double kBandGridCellM = 0.25;

}  // namespace

void SceneContext::BuildMap() {
  const core::Map& map = scene_->map;
  const core::EgoState& e = scene_->ego;
  const double d = e.vehicle.rear_axle_to_center();
  const Vec2 center{e.pose.x + d * std::cos(e.pose.heading),
                    e.pose.y + d * std::sin(e.pose.heading)};
  const double radius = config_.map_radius_m;
  const auto near = [&](const Polygon& p) {
    return p.box.DistanceTo(center) <= radius && core::DistanceToPolygon(p, center) <= radius;
  };

  std::unordered_set<std::string> route(scene_->route.roadblocks.begin(),
                                        scene_->route.roadblocks.end());
  // Drivable area: roadblocks (not connectors), intersections, car parks and
  // generic drivable areas; connector polygons never count (as NAVSIM).
  for (const core::Roadblock& r : map.roadblocks)
    if (!r.connector && near(r.polygon)) drivable_.push_back(r.polygon);
  for (const core::Area& a : map.intersections)
    if (near(a.polygon)) {
      drivable_.push_back(a.polygon);
      intersections_.push_back(a.polygon);
    }
  for (const core::Area& a : map.carparks)
    if (near(a.polygon)) drivable_.push_back(a.polygon);
  for (const core::Area& a : map.drivable_areas)
    if (near(a.polygon)) drivable_.push_back(a.polygon);
  for (const core::Lane& l : map.lanes) {
    if (!near(l.polygon)) continue;
    if (route.count(l.roadblock)) route_lanes_.push_back(l.polygon);
    lanes_.push_back(l.polygon);
  }
  drivable_index_ = core::GridIndex(Boxes(drivable_), kIndexCellM);
  intersection_index_ = core::GridIndex(Boxes(intersections_), kIndexCellM);
  lane_index_ = core::GridIndex(Boxes(lanes_), kIndexCellM);
  route_lane_index_ = core::GridIndex(Boxes(route_lanes_), kIndexCellM);

  // A scene without a centerline gets PDM-Closed's, built from the route as
  // NAVSIM's metric cache builds it (docs/scene-format.md).
  const std::vector<core::Pose2> built = scene_->route.centerline.empty()
                                             ? BuildRouteCenterline(*scene_).path.poses()
                                             : std::vector<core::Pose2>{};
  const std::vector<core::Pose2>& line =
      scene_->route.centerline.empty() ? built : scene_->route.centerline;
  std::vector<Vec2> pts;
  for (const core::Pose2& p : line) pts.push_back({p.x, p.y});
  centerline_ = core::Polyline(std::move(pts));
}

void SceneContext::IndexAreas(const Aabb& region) {
  drivable_grid_ = core::AreaGrid(drivable_, region, kAreaGridCellM);
  intersection_grid_ = core::AreaGrid(intersections_, region, kAreaGridCellM);
  route_lane_grid_ = core::AreaGrid(route_lanes_, region, kAreaGridCellM);
  centerline_grid_ =
      core::BandGrid(centerline_.points(), config_.lk_deviation_m, region, kBandGridCellM);
}

bool SceneContext::AnyContaining(const std::vector<Polygon>& polys, const core::GridIndex& index,
                                 Vec2 p, int* hint) {
  if (hint && *hint >= 0 && core::PolygonContainsStrict(polys[*hint], p)) return true;
  int found = -1;
  index.ForEachNear(p, [&](int i) {
    if (found < 0 && core::PolygonContainsStrict(polys[i], p)) found = i;
  });
  if (hint && found >= 0) *hint = found;
  return found >= 0;
}

void SceneContext::BuildObjects() {
  constexpr double kEps = 1e-9;
  // As far as TTC's last look-ahead reads: state 40 for v2, 49 for v1.1.
  const int steps = std::clamp(
      config_.ttc_last_state + (config_.ttc_lookaheads - 1) * config_.ttc_lookahead_stride + 1,
      kNumStates, kObservationSteps);
  for (const core::SceneObject& obj : scene_->objects) {
    ObjectTrack track;
    track.id = obj.id;
    track.type = obj.type;
    const auto& st = obj.states;
    bool first_seen = false;
    for (int t = 0; t < steps; ++t) {
      const double time = t * kDt;
      core::ObjectState s;
      if (st.size() == 1) {
        s = st[0];  // seen once: present, unchanged, at every step (NAVSIM)
      } else {
        if (time < st.front().t - kEps || time > st.back().t + kEps) continue;
        size_t k = 0;
        while (k + 2 < st.size() && st[k + 1].t < time - kEps) ++k;
        const core::ObjectState& a = st[k];
        const core::ObjectState& b = st[k + 1];
        const double f = std::clamp((time - a.t) / (b.t - a.t), 0.0, 1.0);
        s.pose = {a.pose.x + f * (b.pose.x - a.pose.x), a.pose.y + f * (b.pose.y - a.pose.y),
                  a.pose.heading + f * core::NormalizeAngle(b.pose.heading - a.pose.heading)};
        s.vx = a.vx + f * (b.vx - a.vx);
        s.vy = a.vy + f * (b.vy - a.vy);
      }
      track.present[t] = true;
      track.center[t] = {s.pose.x, s.pose.y};
      track.box[t] =
          core::BoxCorners(track.center[t], s.pose.heading, 0.5 * obj.length, 0.5 * obj.width);
      track.aabb[t] = core::QuadBox(track.box[t]);
      track.swept.Extend(track.aabb[t]);
      if (!first_seen) {
        first_seen = true;
        track.stopped =
            !core::IsAgent(obj.type) || std::hypot(s.vx, s.vy) <= config_.nc_stopped_speed_mps;
      }
    }
    if (!first_seen) continue;
    // An object overlapping the ego at t = 0 is dropped from all steps.
    if (track.present[0] && core::QuadsIntersect(track.box[0], ego_box_now_)) continue;
    objects_.push_back(std::move(track));
  }
}

void SceneContext::BuildLights() {
  constexpr double kEps = 1e-9;
  std::unordered_set<std::string> route(scene_->route.roadblocks.begin(),
                                        scene_->route.roadblocks.end());
  std::vector<std::pair<const core::TrafficLight*, const core::Lane*>> on_route;
  for (const core::TrafficLight& light : scene_->traffic_lights) {
    for (const core::Lane& lane : scene_->map.lanes) {
      if (lane.id == light.lane && route.count(lane.roadblock)) on_route.push_back({&light, &lane});
    }
  }
  for (const auto& [light, lane] : on_route) {
    red_polygons_.push_back(lane->polygon);
    red_lanes_.push_back(lane->id);
  }
  for (int t = 0; t < kNumStates; ++t) {
    const double time = t * kDt;
    for (size_t i = 0; i < on_route.size(); ++i) {
      core::LightState state = core::LightState::kUnknown;
      for (const auto& entry : on_route[i].first->states)
        if (entry.t <= time + kEps) state = entry.state;
      if (state == core::LightState::kRed) red_at_[t].push_back(static_cast<int>(i));
    }
  }
}

void SceneContext::BuildHistory() {
  const auto& h = scene_->history;
  if (h.size() < 2) return;
  // NAVSIM: times arange(start, end, 0.1 s) in microseconds, last one dropped.
  const int64_t start_us = std::llround(h.front().t * 1e6);
  const int64_t end_us = std::llround(h.back().t * 1e6);
  std::vector<int64_t> times;
  for (int64_t t = start_us; t < end_us; t += 100000) times.push_back(t);
  if (!times.empty()) times.pop_back();
  size_t k = 0;
  for (int64_t t_us : times) {
    const double t = static_cast<double>(t_us) * 1e-6;
    while (k + 2 < h.size() && h[k + 1].t < t) ++k;
    const core::HistoryState& a = h[k];
    const core::HistoryState& b = h[k + 1];
    const double f = std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0);
    history_.push_back({a.pose.x + f * (b.pose.x - a.pose.x), a.pose.y + f * (b.pose.y - a.pose.y),
                        a.pose.heading + f * core::NormalizeAngle(b.pose.heading - a.pose.heading),
                        a.ax + f * (b.ax - a.ax), a.ay + f * (b.ay - a.ay)});
  }
}

}  // namespace gtrs::metrics
