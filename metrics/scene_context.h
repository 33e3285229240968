#pragma once

// Everything about a scene that does not depend on the candidate, computed
// once and shared read-only by all scoring threads: the map near the ego with
// spatial indexes, objects on the 0.1 s grid, red-light polygons per step,
// the route centerline and the logged history for comfort.

#include <array>
#include <string>
#include <vector>

#include "core/area_grid.h"
#include "core/geometry.h"
#include "core/scene.h"
#include "metrics/config.h"
#include "metrics/tracker.h"

namespace gtrs::metrics {

// Objects are put on the 0.1 s grid as far as TTC reads: to 4.0 s for v2,
// to 4.9 s for NAVSIM v1.1, whose TTC looks 0.9 s past the last tracked
// state (its metric cache held 5 s of log). Steps past that stay absent.
inline constexpr int kObservationSteps = 50;

// One object on the scoring grid (log replay, no extrapolation).
struct ObjectTrack {
  std::string id;
  core::ObjectType type = core::ObjectType::kVehicle;
  // Stopped per nuPlan's is_track_stopped: static objects always; agents by
  // the speed at their first step on the grid (NAVSIM keeps one record).
  bool stopped = false;
  std::array<bool, kObservationSteps> present{};
  std::array<core::Quad, kObservationSteps> box{};
  std::array<core::Aabb, kObservationSteps> aabb{};
  std::array<core::Vec2, kObservationSteps> center{};
  core::Aabb swept;  // over all present steps
};

// A logged past state for history comfort (rear axle, global).
struct HistorySample {
  double x, y, heading, ax, ay;
};

class SceneContext {
 public:
  // Keeps a reference to `scene`, which must outlive the context.
  SceneContext(const core::Scene& scene, const EpdmsConfig& config);
  // Builds cell grids (core/area_grid.h) of the drivable area, the
  // intersections, the route lanes and lane keeping's band around the
  // centerline over `region`, so that the queries below answer most points
  // there without a polygon or distance test. Worth it
  // for thousands of trajectories; the answers are the same either way.
  void IndexAreas(const core::Aabb& region);
  SceneContext(const SceneContext&) = delete;
  SceneContext& operator=(const SceneContext&) = delete;

  const core::Scene& scene() const { return *scene_; }
  const EpdmsConfig& config() const { return config_; }
  const core::EgoState& ego() const { return scene_->ego; }

  // Map queries (strict point-in-polygon, as shapely's contains / within).
  // `hint` (in/out, may be null) names the polygon tried first: successive
  // queries of one trajectory usually fall in the same one.
  // The cell grids answer inline (a million calls per scene); the polygons
  // only where they cannot.
  bool InDrivableArea(core::Vec2 p, int* hint = nullptr) const {
    return Answer(drivable_grid_.Classify(p),
                  [&] { return AnyContaining(drivable_, drivable_index_, p, hint); });
  }
  bool InIntersection(core::Vec2 p, int* hint = nullptr) const {
    return Answer(intersection_grid_.Classify(p),
                  [&] { return AnyContaining(intersections_, intersection_index_, p, hint); });
  }
  bool InOnRouteLane(core::Vec2 p, int* hint = nullptr) const {
    return Answer(route_lane_grid_.Classify(p),
                  [&] { return AnyContaining(route_lanes_, route_lane_index_, p, hint); });
  }
  // Calls f(lane index) for every lane or connector polygon containing p.
  template <typename F>
  void ForEachLaneContaining(core::Vec2 p, F&& f) const {
    lane_index_.ForEachNear(p, [&](int i) {
      if (core::PolygonContainsStrict(lanes_[i], p)) f(i);
    });
  }

  const std::vector<ObjectTrack>& objects() const { return objects_; }
  // Red lights on route connectors at step t, as indexes of red_light().
  const std::vector<int>& RedLightsAt(int t) const { return red_at_[t]; }
  const core::Polygon& red_light(int i) const { return red_polygons_[i]; }
  int red_light_count() const { return static_cast<int>(red_polygons_.size()); }
  const std::string& red_light_lane(int i) const { return red_lanes_[i]; }
  const core::Polyline& centerline() const { return centerline_; }
  // centerline().WithinDistance(p, config().lk_deviation_m, hint), from the
  // band grid where IndexAreas built one.
  bool NearCenterline(core::Vec2 p, int* hint = nullptr) const {
    return Answer(centerline_grid_.Classify(p),
                  [&] { return centerline_.WithinDistance(p, config_.lk_deviation_m, hint); });
  }
  // History resampled at 0.1 s for HC (NAVSIM: -1.5 ... -0.2 s); empty
  // when the scene has no history.
  const std::vector<HistorySample>& history() const { return history_; }
  const core::Quad& ego_box_now() const { return ego_box_now_; }

 private:
  // A grid's answer, or the exact test's where the grid has none.
  template <typename Exact>
  static bool Answer(core::GridAnswer cell, Exact exact) {
    return cell == core::GridAnswer::kNear ? exact() : cell == core::GridAnswer::kInside;
  }
  // Some polygon strictly contains p; `hint` (in/out, may be null) is tried
  // first and set to the polygon found.
  static bool AnyContaining(const std::vector<core::Polygon>& polys, const core::GridIndex& index,
                            core::Vec2 p, int* hint);
  void BuildMap();
  void BuildObjects();
  void BuildLights();
  void BuildHistory();

  const core::Scene* scene_;
  EpdmsConfig config_;

  std::vector<core::Polygon> drivable_;
  core::GridIndex drivable_index_;
  core::AreaGrid drivable_grid_;
  std::vector<core::Polygon> intersections_;
  core::GridIndex intersection_index_;
  core::AreaGrid intersection_grid_;
  std::vector<core::Polygon> lanes_;
  std::vector<bool> lane_on_route_;
  core::GridIndex lane_index_;
  std::vector<core::Polygon> route_lanes_;  // lanes and connectors of route roadblocks
  core::GridIndex route_lane_index_;
  core::AreaGrid route_lane_grid_;

  std::vector<ObjectTrack> objects_;
  std::vector<core::Polygon> red_polygons_;
  std::vector<std::string> red_lanes_;  // the connector id of each red_polygons_ entry
  std::array<std::vector<int>, kNumStates> red_at_;
  core::Polyline centerline_;
  core::BandGrid centerline_grid_;
  std::vector<HistorySample> history_;
  core::Quad ego_box_now_;
};

// Ego box of a rear-axle pose.
core::Quad EgoBox(const core::VehicleParams& v, double x, double y, double heading);

}  // namespace gtrs::metrics
