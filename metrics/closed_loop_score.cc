#include "metrics/closed_loop_score.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "core/error.h"
#include "metrics/comfort.h"
#include "metrics/savgol.h"

namespace gtrs::metrics {

namespace {

using core::Vec2;

constexpr const char* kWhere = "cls input";
constexpr double kStepS = 0.1;
constexpr double kStepToleranceS = 1e-6;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Lanes / connectors a point belongs to, as indexes into Map::lanes in map
// order (nuPlan's lists of GraphEdgeMapObject).
using RouteObjs = std::vector<int>;

std::string Num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

bool Contains(const RouteObjs& objs, int id) {
  return std::find(objs.begin(), objs.end(), id) != objs.end();
}

void AppendNew(const RouteObjs& from, RouteObjs* to) {
  for (int id : from)
    if (!Contains(*to, id)) to->push_back(id);
}

// Sorted-unique id sets for the corner tests.
using IdSet = std::vector<int>;
IdSet MakeSet(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}
IdSet Union(const IdSet& a, const IdSet& b) {
  IdSet out;
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}
IdSet Intersect(const IdSet& a, const IdSet& b) {
  IdSet out;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

// A broad-phase grid over polygons, skipping empty ones (their boxes are
// unbounded), with a cell size that keeps the grid small on any map extent.
class PolygonGrid {
 public:
  explicit PolygonGrid(const std::vector<const core::Polygon*>& polygons) {
    std::vector<core::Aabb> boxes;
    core::Aabb all;
    for (int i = 0; i < static_cast<int>(polygons.size()); ++i) {
      if (polygons[i]->ring.size() < 3) continue;  // holds no point
      item_.push_back(i);
      boxes.push_back(polygons[i]->box);
      all.Extend(polygons[i]->box);
    }
    if (boxes.empty()) return;
    const double extent = std::max(all.max_x - all.min_x, all.max_y - all.min_y);
    grid_ = core::GridIndex(boxes, std::max(kMinCellM, extent / kMaxCellsPerSide));
  }
  // f(polygon index) for a superset of the polygons whose box holds p.
  template <typename F>
  void ForEachNear(Vec2 p, F&& f) const {
    grid_.ForEachNear(p, [&](int i) { f(item_[i]); });
  }

 private:
  static constexpr double kMinCellM = 10.0;
  static constexpr double kMaxCellsPerSide = 256.0;
  std::vector<int> item_;
  core::GridIndex grid_;
};

std::vector<const core::Polygon*> LanePolygons(const core::Map& map) {
  std::vector<const core::Polygon*> out;
  for (const core::Lane& l : map.lanes) out.push_back(&l.polygon);
  return out;
}
std::vector<const core::Polygon*> DrivablePolygons(const core::Map& map) {
  std::vector<const core::Polygon*> out;
  for (const core::Roadblock& r : map.roadblocks)
    if (!r.connector) out.push_back(&r.polygon);
  for (const auto* list : {&map.intersections, &map.carparks, &map.drivable_areas})
    for (const core::Area& a : *list) out.push_back(&a.polygon);
  return out;
}
std::vector<const core::Polygon*> IntersectionPolygons(const core::Map& map) {
  std::vector<const core::Polygon*> out;
  for (const core::Area& a : map.intersections) out.push_back(&a.polygon);
  return out;
}

// The map queries nuPlan's metrics make, on the given Map's polygons.
class MapView {
 public:
  explicit MapView(const core::Map& map)
      : map_(map),
        lane_grid_(LanePolygons(map)),
        drivable_(DrivablePolygons(map)),
        drivable_grid_(drivable_),
        intersection_grid_(IntersectionPolygons(map)) {
    const int n = static_cast<int>(map.lanes.size());
    std::unordered_map<std::string, int> index;
    for (int i = 0; i < n; ++i) index.emplace(map.lanes[i].id, i);  // first of duplicates wins
    outgoing_.resize(n);
    incoming_.resize(n);
    for (int i = 0; i < n; ++i) {
      for (const std::string& s : map.lanes[i].successors) {
        const auto it = index.find(s);
        if (it == index.end()) continue;  // leaves the cropped map
        if (!Contains(outgoing_[i], it->second)) outgoing_[i].push_back(it->second);
        if (!Contains(incoming_[it->second], i)) incoming_[it->second].push_back(i);
      }
    }
    baselines_.resize(n);
  }

  bool IsConnector(int lane) const { return map_.lanes[lane].connector; }
  const core::Lane& lane(int i) const { return map_.lanes[i]; }
  const RouteObjs& Outgoing(int lane) const { return outgoing_[lane]; }
  const RouteObjs& Incoming(int lane) const { return incoming_[lane]; }

  // GraphEdgeMapObject.contains_point: shapely contains (strict).
  bool LaneContains(int lane, Vec2 p) const {
    return core::PolygonContainsStrict(map_.lanes[lane].polygon, p);
  }
  double DistanceToLane(int lane, Vec2 p) const {
    return core::DistanceToPolygon(map_.lanes[lane].polygon, p);
  }

  // route_extractor.get_current_route_objects: the lane holding p, else
  // every connector holding p.
  RouteObjs CurrentRouteObjects(Vec2 p) const {
    RouteObjs lanes, connectors;
    lane_grid_.ForEachNear(p, [&](int i) {
      if (!LaneContains(i, p)) return;
      (IsConnector(i) ? connectors : lanes).push_back(i);
    });
    if (!lanes.empty()) {
      // nuPlan asserts a single lane here; take the first in map order.
      return {*std::min_element(lanes.begin(), lanes.end())};
    }
    std::sort(connectors.begin(), connectors.end());
    return connectors;
  }

  bool InDrivableArea(Vec2 p) const {
    bool in = false;
    drivable_grid_.ForEachNear(p, [&](int i) {
      if (!in && core::PolygonContainsStrict(*drivable_[i], p)) in = true;
    });
    return in;
  }

  bool InIntersection(Vec2 p) const {
    bool in = false;
    intersection_grid_.ForEachNear(p, [&](int i) {
      if (!in && core::PolygonContainsStrict(map_.intersections[i].polygon, p)) in = true;
    });
    return in;
  }

  // get_distance_to_nearest_map_object(DRIVABLE_AREA); infinity when the
  // layer is empty (nuPlan: None).
  double DistanceToDrivableArea(Vec2 p) const {
    double best = kInf;
    for (const core::Polygon* poly : drivable_) {
      if (poly->box.DistanceTo(p) >= best) continue;
      best = std::min(best, core::DistanceToPolygon(*poly, p));
    }
    return best;
  }

  // The baseline's linestring.project(p); built on first use.
  double ProjectOnBaseline(int lane, Vec2 p) const {
    if (!baselines_[lane])
      baselines_[lane] = std::make_unique<core::Polyline>(map_.lanes[lane].centerline);
    return baselines_[lane]->Project(p);
  }

 private:
  const core::Map& map_;
  PolygonGrid lane_grid_;
  std::vector<const core::Polygon*> drivable_;
  PolygonGrid drivable_grid_;
  PolygonGrid intersection_grid_;
  std::vector<RouteObjs> outgoing_, incoming_;
  mutable std::vector<std::unique_ptr<core::Polyline>> baselines_;
};

// route_extractor.get_route_obj_with_candidates (candidates non-empty).
RouteObjs WithCandidates(const MapView& m, Vec2 p, const RouteObjs& candidates) {
  RouteObjs out;
  for (int c : candidates)
    if (m.LaneContains(c, p)) out.push_back(c);
  if (out.empty() && candidates.size() == 1) {
    for (int next : m.Outgoing(candidates[0]))
      if (m.LaneContains(next, p)) out.push_back(next);
  }
  return out;
}

// route_extractor.remove_extra_lane_connectors, walking from the end.
void RemoveExtraLaneConnectors(const MapView& m, std::vector<RouteObjs>* route) {
  std::vector<RouteObjs>& r = *route;
  const int n = static_cast<int>(r.size());
  for (int ind = 1; ind < n; ++ind) {
    const int cur = n - 1 - ind;
    const RouteObjs& next = r[cur + 1];  // already culled
    const RouteObjs original = r[cur];
    if (original.size() <= 1) continue;
    if (original.size() > next.size()) {
      bool all_in = true;
      for (int id : next) all_in = all_in && Contains(original, id);
      if (all_in) r[cur] = next;  // nuPlan: an empty next empties this one too
    }
    // nuPlan re-tests the unchanged list here, so it goes on with `original`.
    if (!next.empty() && !m.IsConnector(next[0])) {
      const RouteObjs& incoming = m.Incoming(next[0]);
      RouteObjs keep;
      for (int id : original)
        if (Contains(incoming, id)) keep.push_back(id);
      if (!keep.empty()) r[cur] = keep;
    }
  }
}

// route_extractor.get_route: the lanes / connectors of each box centre.
std::vector<RouteObjs> GetRoute(const MapView& m, const std::vector<Vec2>& points,
                                const ClsConfig& c) {
  std::vector<RouteObjs> route;
  route.reserve(points.size());
  RouteObjs curr;
  for (size_t ind = 0; ind < points.size(); ++ind) {
    const Vec2 p = points[ind];
    if (!curr.empty()) curr = WithCandidates(m, p, curr);
    if (curr.empty()) {
      curr = m.CurrentRouteObjects(p);
      // A pose that strays into another connector (or off the connectors
      // inside an intersection) keeps the previous connectors still near.
      if (ind > 1 && !route.back().empty() && m.IsConnector(route.back()[0]) &&
          ((!curr.empty() && m.IsConnector(curr[0])) || (curr.empty() && m.InIntersection(p)))) {
        RouteObjs near;
        for (int id : route.back())
          if (m.DistanceToLane(id, p) < c.route_connector_proximity_m) near.push_back(id);
        if (!near.empty()) curr = near;
      }
    }
    route.push_back(curr);
  }
  RemoveExtraLaneConnectors(m, &route);
  return route;
}

using CornerObjs = std::array<RouteObjs, 4>;  // FL, RL, RR, FR

// route_extractor.extract_corners_route, with nuPlan's candidate sets
// (including its growing the set while at the second pose).
std::vector<CornerObjs> CornersRoute(const MapView& m, const std::vector<core::Quad>& boxes) {
  std::vector<CornerObjs> out(boxes.size());
  RouteObjs candidates;
  for (size_t ind = 0; ind < boxes.size(); ++ind) {
    RouteObjs next_candidates;
    for (int c = 0; c < 4; ++c) {
      const Vec2 corner = boxes[ind][c];
      RouteObjs objs;
      if (!candidates.empty()) objs = WithCandidates(m, corner, candidates);
      if (objs.empty()) {
        objs = m.CurrentRouteObjects(corner);
        if (ind == 1) AppendNew(objs, &candidates);
      }
      AppendNew(objs, &next_candidates);
      out[ind][c] = std::move(objs);
    }
    candidates = std::move(next_candidates);
  }
  return out;
}

IdSet EdgeIds(const MapView& m, const RouteObjs& objs, bool outgoing) {
  std::vector<int> ids;
  for (int id : objs) {
    const RouteObjs& e = outgoing ? m.Outgoing(id) : m.Incoming(id);
    ids.insert(ids.end(), e.begin(), e.end());
  }
  return MakeSet(std::move(ids));
}

// extract_common_or_connecting_route_objs, truthiness only: all four corners
// in one lane / connector, or in connected ones (rear corners in the same or
// successive objects, each front corner in the same or a following object of
// the opposite rear corner).
bool CornersInCommonOrConnected(const MapView& m, const CornerObjs& corners) {
  for (const RouteObjs& objs : corners)
    if (objs.empty()) return false;
  std::array<IdSet, 4> ids;
  for (int c = 0; c < 4; ++c) ids[c] = MakeSet(corners[c]);
  if (!Intersect(Intersect(ids[0], ids[1]), Intersect(ids[2], ids[3])).empty()) return true;
  const IdSet& fl = ids[0];
  const IdSet& rl = ids[1];
  const IdSet& rr = ids[2];
  const IdSet& fr = ids[3];
  const IdSet rr_or_out = Union(rr, EdgeIds(m, corners[2], true));
  const IdSet rl_or_out = Union(rl, EdgeIds(m, corners[1], true));
  const IdSet rear = Union(Intersect(rl, rr_or_out), Intersect(rr, rl_or_out));
  if (rear.empty()) return false;
  const IdSet fl_rr = Intersect(Union(fl, EdgeIds(m, corners[0], false)), rr_or_out);
  const IdSet fr_rl = Intersect(Union(fr, EdgeIds(m, corners[3], false)), rl_or_out);
  return !Intersect(fl_rr, fr_rl).empty();
}

struct Box {
  double x, y, heading, length, width;
};
core::Quad Corners(const Box& b) {
  return core::BoxCorners({b.x, b.y}, b.heading, 0.5 * b.length, 0.5 * b.width);
}
// oriented_box.in_collision: centres closer than the two half diagonals, then
// the exact (touching counts) intersection.
bool InCollision(const Box& a, const Box& b) {
  const double radius = (std::hypot(a.width, a.length) + std::hypot(b.width, b.length)) / 2.0;
  if (!(std::hypot(a.x - b.x, a.y - b.y) < radius)) return false;
  return core::QuadsIntersect(Corners(a), Corners(b));
}

// idm.utils.get_agent_relative_angle, unclamped as nuPlan has it.
double RelativeAngle(const core::Pose2& ego, Vec2 agent) {
  return core::RelativeAngle(ego.x, ego.y, ego.heading, agent);
}

double DegToRad(double d) { return d * std::numbers::pi / 180.0; }

bool IsAgent(const ClsObject& o) { return core::IsAgent(o.type); }
double ObjectSpeed(const ClsObject& o) { return IsAgent(o) ? std::hypot(o.vx_mps, o.vy_mps) : 0.0; }
Box ObjectBox(const ClsObject& o) {
  return {o.center.x, o.center.y, o.center.heading, o.length_m, o.width_m};
}

enum class CollisionType { kStoppedEgo, kStoppedTrack, kActiveFront, kActiveRear, kActiveLateral };

// Validation builds field names only for the value that fails (it runs on
// every object of every step).
template <typename Name>
void RequireFinite(double v, const Name& name) {
  if (!std::isfinite(v)) throw core::InputError(kWhere, name() + ": not finite (" + Num(v) + ")");
}
template <typename Name>
void RequireFinitePose(const core::Pose2& p, const Name& name) {
  RequireFinite(p.x, [&] { return name() + ".x"; });
  RequireFinite(p.y, [&] { return name() + ".y"; });
  RequireFinite(p.heading, [&] { return name() + ".heading"; });
}
template <typename Name>
void RequireFinitePolygon(const core::Polygon& poly, const Name& name) {
  for (size_t i = 0; i < poly.ring.size(); ++i) {
    RequireFinite(poly.ring[i].x, [&] { return name() + "[" + std::to_string(i) + "].x"; });
    RequireFinite(poly.ring[i].y, [&] { return name() + "[" + std::to_string(i) + "].y"; });
  }
}
std::string Indexed(const char* list, size_t i) { return list + ("[" + std::to_string(i) + "]"); }

void ValidateInput(const ClsInput& in) {
  const size_t n = in.ego.size();
  core::Require(n > 0, kWhere, "ego: empty drive");
  core::Require(
      n >= 4, kWhere,
      "ego: " + std::to_string(n) + " steps; nuPlan's comfort filters need at least 4 (0.3 s)");
  core::Require(in.objects.size() == n, kWhere,
                "objects: " + std::to_string(in.objects.size()) + " lists for " +
                    std::to_string(n) + " ego steps (one per step)");
  for (size_t k = 0; k < n; ++k) {
    const ClsEgoState& e = in.ego[k];
    const auto f = [&](const char* field) {
      return [&k, field] { return Indexed("ego", k) + "." + field; };
    };
    RequireFinite(e.t_s, f("t_s"));
    RequireFinitePose(e.rear_axle, f("rear_axle"));
    RequireFinite(e.vx_mps, f("vx_mps"));
    RequireFinite(e.vy_mps, f("vy_mps"));
    RequireFinite(e.ax_mps2, f("ax_mps2"));
    RequireFinite(e.ay_mps2, f("ay_mps2"));
    RequireFinite(e.yaw_rate_radps, f("yaw_rate_radps"));
    RequireFinite(e.yaw_accel_radps2, f("yaw_accel_radps2"));
    if (k > 0) {
      const double dt = e.t_s - in.ego[k - 1].t_s;
      if (!(std::abs(dt - kStepS) <= kStepToleranceS))
        throw core::InputError(kWhere, Indexed("ego", k) + ".t_s: " + Num(dt) + " s after " +
                                           Indexed("ego", k - 1) + ", steps must be 0.1 s apart");
    }
    for (size_t j = 0; j < in.objects[k].size(); ++j) {
      const ClsObject& o = in.objects[k][j];
      const auto g = [&](const char* field) {
        return [&k, &j, field] { return Indexed("objects", k) + Indexed("", j) + "." + field; };
      };
      RequireFinite(o.length_m, g("length_m"));
      RequireFinite(o.width_m, g("width_m"));
      if (!(o.length_m >= 0.0 && o.width_m >= 0.0))
        throw core::InputError(kWhere,
                               Indexed("objects", k) + Indexed("", j) + ": negative box size");
      RequireFinitePose(o.center, g("center"));
      RequireFinite(o.vx_mps, g("vx_mps"));
      RequireFinite(o.vy_mps, g("vy_mps"));
    }
  }
  const core::VehicleParams& v = in.vehicle;
  for (const auto& [value, name] :
       {std::pair{v.width, "width"}, std::pair{v.front_length, "front_length"},
        std::pair{v.rear_length, "rear_length"}, std::pair{v.wheel_base, "wheel_base"}}) {
    RequireFinite(value, [name = name] { return std::string("vehicle.") + name; });
  }
  core::Require(v.width > 0.0 && v.front_length + v.rear_length > 0.0, kWhere,
                "vehicle: the ego box has no area");
  core::Require(!in.expert.empty(), kWhere, "expert: empty (nuPlan compares with the expert)");
  for (size_t k = 0; k < in.expert.size(); ++k)
    RequireFinitePose(in.expert[k], [&] { return Indexed("expert", k); });
  for (size_t i = 0; i < in.map.lanes.size(); ++i) {
    const core::Lane& l = in.map.lanes[i];
    const auto f = [&] { return Indexed("map.lanes", i); };
    RequireFinitePolygon(l.polygon, [&] { return f() + ".polygon"; });
    for (size_t j = 0; j < l.centerline.size(); ++j) {
      RequireFinite(l.centerline[j].x, [&] { return f() + Indexed(".centerline", j) + ".x"; });
      RequireFinite(l.centerline[j].y, [&] { return f() + Indexed(".centerline", j) + ".y"; });
    }
    if (l.speed_limit_mps)
      RequireFinite(*l.speed_limit_mps, [&] { return f() + ".speed_limit_mps"; });
  }
  for (size_t i = 0; i < in.map.roadblocks.size(); ++i)
    RequireFinitePolygon(in.map.roadblocks[i].polygon,
                         [&] { return Indexed("map.roadblocks", i) + ".polygon"; });
  const std::pair<const std::vector<core::Area>*, const char*> areas[] = {
      {&in.map.intersections, "map.intersections"},
      {&in.map.carparks, "map.carparks"},
      {&in.map.drivable_areas, "map.drivable_areas"}};
  for (const auto& [list, name] : areas)
    for (size_t i = 0; i < list->size(); ++i)
      RequireFinitePolygon((*list)[i].polygon,
                           [&, name = name] { return Indexed(name, i) + ".polygon"; });
}

// nuPlan's savgol_filter(...) then np.round(..., 8), window min(w, n).
std::vector<double> Filtered(const std::vector<double>& x, int window, int order, int deriv,
                             double delta) {
  const int n = static_cast<int>(x.size());
  std::vector<double> out(n);
  FilterRounded(SavgolFilter(std::min(window, n), order, deriv, delta), x.data(), n, out.data());
  return out;
}

bool AllWithin(const std::vector<double>& x, double lo, double hi) {
  return metrics::AllWithin(x.data(), static_cast<int>(x.size()), lo, hi);
}

double Comfortable(const ClsInput& in, const ClsConfig& c) {
  const int n = static_cast<int>(in.ego.size());
  // approximate_derivatives: the mean step of the time stamps.
  const double delta = (in.ego.back().t_s - in.ego.front().t_s) / (n - 1);
  const double d = in.vehicle.rear_axle_to_center();
  std::vector<double> lon(n), lat(n), mag(n), heading(n);
  for (int k = 0; k < n; ++k) {
    const ClsEgoState& e = in.ego[k];
    const double w = e.yaw_rate_radps;
    // DynamicCarState.center_acceleration_2d: displacement (d, 0).
    lon[k] = e.ax_mps2 + d * w * w + d * e.yaw_accel_radps2;
    lat[k] = e.ay_mps2;
    mag[k] = std::hypot(e.ax_mps2, e.ay_mps2);  // DynamicCarState.acceleration: rear axle
    heading[k] = e.rear_axle.heading;
  }
  const std::vector<double> lon_accel = Filtered(lon, 8, 2, 0, 1.0);
  if (!AllWithin(lon_accel, c.min_lon_accel_mps2, c.max_lon_accel_mps2)) return 0.0;
  const std::vector<double> lat_accel = Filtered(lat, 8, 2, 0, 1.0);
  if (!AllWithin(lat_accel, -c.max_abs_lat_accel_mps2, c.max_abs_lat_accel_mps2)) return 0.0;
  const std::vector<double> jerk = Filtered(Filtered(mag, 8, 2, 0, 1.0), 15, 2, 1, delta);
  if (!AllWithin(jerk, -c.max_abs_jerk_mps3, c.max_abs_jerk_mps3)) return 0.0;
  const std::vector<double> lon_jerk = Filtered(lon_accel, 15, 2, 1, delta);
  if (!AllWithin(lon_jerk, -c.max_abs_lon_jerk_mps3, c.max_abs_lon_jerk_mps3)) return 0.0;
  std::vector<double> unwrapped(n);
  PhaseUnwrap(heading.data(), n, unwrapped.data());  // state_extractors.phase_unwrap
  // extract_ego_yaw_rate leaves approximate_derivatives' window of 5.
  const std::vector<double> yaw_rate = Filtered(unwrapped, 5, 2, 1, delta);
  if (!AllWithin(yaw_rate, -c.max_abs_yaw_rate_radps, c.max_abs_yaw_rate_radps)) return 0.0;
  const std::vector<double> yaw_accel = Filtered(unwrapped, 5, 3, 2, delta);
  if (!AllWithin(yaw_accel, -c.max_abs_yaw_accel_radps2, c.max_abs_yaw_accel_radps2)) return 0.0;
  return 1.0;
}

double CollisionScore(int count, int max_violations) {
  return std::max(0.0, 1.0 - static_cast<double>(count) / (max_violations + 1));
}

}  // namespace

void ValidateClsConfig(const ClsConfig& c) {
  std::vector<std::string> problems;
  const auto check = [&](bool ok, const std::string& what) {
    if (!ok) problems.push_back(what);
  };
  const std::pair<double, const char*> finite[] = {
      {c.collision_stopped_speed_mps, "collision_stopped_speed_mps"},
      {c.behind_angle_deg, "behind_angle_deg"},
      {c.ahead_angle_deg, "ahead_angle_deg"},
      {c.dac_max_violation_m, "dac_max_violation_m"},
      {c.route_connector_proximity_m, "route_connector_proximity_m"},
      {c.ddc_compliance_threshold_m, "ddc_compliance_threshold_m"},
      {c.ddc_violation_threshold_m, "ddc_violation_threshold_m"},
      {c.ddc_time_horizon_s, "ddc_time_horizon_s"},
      {c.progress_threshold_m, "progress_threshold_m"},
      {c.min_progress_ratio, "min_progress_ratio"},
      {c.ttc_time_step_s, "ttc_time_step_s"},
      {c.ttc_time_horizon_s, "ttc_time_horizon_s"},
      {c.ttc_least_min_s, "ttc_least_min_s"},
      {c.ttc_stopped_speed_mps, "ttc_stopped_speed_mps"},
      {c.max_overspeed_mps, "max_overspeed_mps"},
      {c.min_lon_accel_mps2, "min_lon_accel_mps2"},
      {c.max_lon_accel_mps2, "max_lon_accel_mps2"},
      {c.max_abs_lat_accel_mps2, "max_abs_lat_accel_mps2"},
      {c.max_abs_jerk_mps3, "max_abs_jerk_mps3"},
      {c.max_abs_lon_jerk_mps3, "max_abs_lon_jerk_mps3"},
      {c.max_abs_yaw_rate_radps, "max_abs_yaw_rate_radps"},
      {c.max_abs_yaw_accel_radps2, "max_abs_yaw_accel_radps2"},
      {c.weight_progress, "weight_progress"},
      {c.weight_ttc, "weight_ttc"},
      {c.weight_speed_limit, "weight_speed_limit"},
      {c.weight_comfort, "weight_comfort"}};
  for (const auto& [v, name] : finite) check(std::isfinite(v), std::string(name) + " not finite");
  check(c.max_collisions_vru >= 0 && c.max_collisions_vehicle >= 0 && c.max_collisions_object >= 0,
        "max_collisions_*: must be >= 0");
  check(c.ttc_time_step_s > 0.0, "ttc_time_step_s: must be > 0");
  check(c.ttc_time_horizon_s >= 0.0, "ttc_time_horizon_s: must be >= 0");
  check(c.ttc_time_horizon_s / c.ttc_time_step_s <= 1e4, "ttc_time_horizon_s: over 1e4 steps");
  check(c.ddc_time_horizon_s >= 0.0, "ddc_time_horizon_s: must be >= 0");
  check(c.ddc_time_horizon_s / kStepS <= 1e6, "ddc_time_horizon_s: too long");
  check(c.weight_progress >= 0.0 && c.weight_ttc >= 0.0 && c.weight_speed_limit >= 0.0 &&
            c.weight_comfort >= 0.0,
        "weight_*: must be >= 0");
  if (problems.empty()) return;
  std::string all;
  for (const std::string& p : problems) all += (all.empty() ? "" : "; ") + p;
  throw core::InputError("cls config", all);
}

double CombineCls(const ClsScores& s, const ClsConfig& c) {
  const double multiplier = s.no_at_fault_collisions * s.drivable_area_compliance *
                            s.driving_direction_compliance * s.making_progress;
  const double sum_weights =
      c.weight_progress + c.weight_ttc + c.weight_speed_limit + c.weight_comfort;
  const double weighted =
      c.weight_progress * s.progress_along_expert_route + c.weight_ttc * s.ttc_within_bound +
      c.weight_speed_limit * s.speed_limit_compliance + c.weight_comfort * s.comfortable;
  return multiplier * (sum_weights > 0.0 ? weighted / sum_weights : 0.0);
}

ClsScores ClosedLoopScore(const ClsInput& in, const ClsConfig& c) {
  ValidateClsConfig(c);
  ValidateInput(in);
  const int n = static_cast<int>(in.ego.size());
  const MapView map(in.map);
  const core::VehicleParams& veh = in.vehicle;
  const double d_center = veh.rear_axle_to_center();
  const double ego_length = veh.front_length + veh.rear_length;

  // Ego box centre, box, speed per step.
  std::vector<Vec2> centers(n);
  std::vector<Box> ego_boxes(n);
  std::vector<core::Quad> ego_quads(n);
  std::vector<double> speed(n);
  for (int k = 0; k < n; ++k) {
    const core::Pose2& p = in.ego[k].rear_axle;
    centers[k] = {p.x + d_center * std::cos(p.heading), p.y + d_center * std::sin(p.heading)};
    ego_boxes[k] = {centers[k].x, centers[k].y, p.heading, ego_length, veh.width};
    ego_quads[k] = Corners(ego_boxes[k]);
    speed[k] = std::hypot(in.ego[k].vx_mps, in.ego[k].vy_mps);
  }

  // ego_lane_change's products: the centre's route and whether all corners
  // sit in common or connected lanes / connectors.
  const std::vector<RouteObjs> route = GetRoute(map, centers, c);
  const std::vector<CornerObjs> corners = CornersRoute(map, ego_quads);
  std::vector<bool> common(n);
  for (int k = 0; k < n; ++k) common[k] = CornersInCommonOrConnected(map, corners[k]);

  ClsScores s;

  // --- no_ego_at_fault_collisions ---
  std::unordered_set<std::string> collided;
  std::vector<std::vector<std::string>> collided_at(n);
  std::vector<bool> at_fault_at(n, false);
  const double behind_rad = DegToRad(c.behind_angle_deg);
  for (int k = 0; k < n; ++k) {
    for (const ClsObject& o : in.objects[k]) {
      if (collided.count(o.id) || !InCollision(ego_boxes[k], ObjectBox(o))) continue;
      collided.insert(o.id);
      collided_at[k].push_back(o.id);
      ++s.collisions;
      CollisionType type;
      if (speed[k] <= c.collision_stopped_speed_mps) {
        type = CollisionType::kStoppedEgo;
      } else if (!IsAgent(o) || ObjectSpeed(o) <= c.collision_stopped_speed_mps) {
        type = CollisionType::kStoppedTrack;
      } else if (RelativeAngle(in.ego[k].rear_axle, {o.center.x, o.center.y}) > behind_rad) {
        type = CollisionType::kActiveRear;
      } else if (core::SegmentIntersectsQuad(ego_quads[k][0], ego_quads[k][3],
                                             Corners(ObjectBox(o)))) {
        type = CollisionType::kActiveFront;
      } else {
        type = CollisionType::kActiveLateral;
      }
      const bool at_fault = type == CollisionType::kActiveFront ||
                            type == CollisionType::kStoppedTrack ||
                            (type == CollisionType::kActiveLateral && !common[k]);
      if (!at_fault) continue;
      at_fault_at[k] = true;
      if (s.first_at_fault_step < 0) s.first_at_fault_step = k;
      switch (o.type) {
        case core::ObjectType::kPedestrian:
        case core::ObjectType::kBicycle:
          ++s.at_fault_collisions_vru;
          break;
        case core::ObjectType::kVehicle:
          ++s.at_fault_collisions_vehicle;
          break;
        case core::ObjectType::kStatic:
          ++s.at_fault_collisions_object;
          break;
      }
    }
  }
  const int at_fault_total =
      s.at_fault_collisions_vru + s.at_fault_collisions_vehicle + s.at_fault_collisions_object;
  s.no_at_fault_collisions =
      at_fault_total == 0
          ? 1.0
          : CollisionScore(s.at_fault_collisions_vru, c.max_collisions_vru) *
                CollisionScore(s.at_fault_collisions_vehicle, c.max_collisions_vehicle) *
                CollisionScore(s.at_fault_collisions_object, c.max_collisions_object);

  // --- drivable_area_compliance ---
  bool far = false;
  for (int k = 0; k < n && !far; ++k) {
    for (int q = 0; q < 4 && !far; ++q) {
      const Vec2 corner = ego_quads[k][q];
      if (!corners[k][q].empty() || map.InDrivableArea(corner)) continue;
      bool near_center_lane = false;
      for (int id : route[k])
        near_center_lane =
            near_center_lane || map.DistanceToLane(id, corner) < c.dac_max_violation_m;
      if (near_center_lane) continue;
      far = !(map.DistanceToDrivableArea(corner) < c.dac_max_violation_m);
    }
  }
  s.drivable_area_compliance = far ? 0.0 : 1.0;

  // --- driving_direction_compliance ---
  {
    std::vector<double> progress(n, 0.0);
    int prev_id = route[0].empty() ? -1 : route[0][0];
    bool has_prev = false;
    double prev_distance = 0.0;
    for (int k = 0; k < n; ++k) {
      if (route[k].empty()) continue;  // no lane, no direction (and no reset, as nuPlan)
      const int id = route[k][0];
      if (prev_id >= 0 && id == prev_id) {
        const double distance = map.ProjectOnBaseline(id, centers[k]);
        progress[k] = has_prev && distance != 0.0 ? distance - prev_distance : 0.0;
        prev_distance = distance;
        has_prev = true;
      } else {
        has_prev = false;
        prev_id = id;
      }
    }
    const int horizon = static_cast<int>(std::floor(c.ddc_time_horizon_s / kStepS + 1e-9));
    double min_sum = kInf;
    for (int k = 0; k < n; ++k) {
      double sum = 0.0;
      for (int j = std::max(0, k - horizon); j <= k; ++j) sum += progress[j];
      min_sum = std::min(min_sum, sum);
    }
    s.max_wrong_way_m = std::abs(min_sum);
    s.driving_direction_compliance = s.max_wrong_way_m < c.ddc_compliance_threshold_m  ? 1.0
                                     : s.max_wrong_way_m < c.ddc_violation_threshold_m ? 0.5
                                                                                       : 0.0;
  }

  // --- ego_progress_along_expert_route and ego_is_making_progress ---
  {
    std::vector<Vec2> expert(in.expert.size());
    for (size_t k = 0; k < in.expert.size(); ++k) {
      const core::Pose2& p = in.expert[k];
      expert[k] = {p.x + d_center * std::cos(p.heading), p.y + d_center * std::sin(p.heading)};
    }
    const core::Polyline path(expert);
    s.ego_progress_m = path.Project(centers.back()) - path.Project(centers.front());
    s.expert_progress_m = path.Project(expert.back()) - path.Project(expert.front());
    const double t = c.progress_threshold_m;
    s.progress_along_expert_route =
        s.ego_progress_m < -t
            ? 0.0
            : std::min(1.0, std::max(s.ego_progress_m, t) / std::max(s.expert_progress_m, t));
    s.making_progress = s.progress_along_expert_route >= c.min_progress_ratio ? 1.0 : 0.0;
  }

  // --- time_to_collision_within_bound ---
  {
    const double dt = c.ttc_time_step_s;
    const double horizon = c.ttc_time_horizon_s;
    // np.arange(dt, horizon, dt): ceil((stop - start) / step) values.
    const int projections = std::max(0, static_cast<int>(std::ceil((horizon - dt) / dt)));
    const double ahead_rad = DegToRad(c.ahead_angle_deg);
    std::unordered_set<std::string> excluded;
    s.min_ttc_s = kInf;
    bool within = true;
    struct Track {
      Box box;
      double dx, dy;
    };
    std::vector<Track> tracks;
    std::vector<int> relevant;
    for (int k = 0; k < n; ++k) {
      excluded.insert(collided_at[k].begin(), collided_at[k].end());
      double ttc = kInf;
      if (at_fault_at[k]) {
        ttc = 0.0;
      } else if (speed[k] > c.ttc_stopped_speed_mps) {
        const core::Pose2& rear = in.ego[k].rear_axle;
        // Lateral objects count too while between lanes or in a junction.
        const bool wide = !common[k] || map.InIntersection({rear.x, rear.y});
        tracks.clear();
        for (const ClsObject& o : in.objects[k]) {
          if (excluded.count(o.id)) continue;
          const double angle = RelativeAngle(rear, {o.center.x, o.center.y});
          if (!(angle < ahead_rad || (wide && !(angle > behind_rad)))) continue;
          const double v = ObjectSpeed(o);
          tracks.push_back({ObjectBox(o), std::cos(o.center.heading) * v * dt,
                            std::sin(o.center.heading) * v * dt});
        }
        if (!tracks.empty()) {
          Box ego = ego_boxes[k];
          const double ego_dx = std::cos(ego.heading) * speed[k] * dt;
          const double ego_dy = std::sin(ego.heading) * speed[k] * dt;
          const double steps = horizon / dt;
          // Boxes swept over the horizon must overlap for a track to matter.
          const auto elongated = [&](const Box& b, double dx, double dy) {
            return Box{steps / 2 * dx + b.x, steps / 2 * dy + b.y, b.heading,
                       b.length + std::hypot(dx * horizon / dt, dy * horizon / dt), b.width};
          };
          const Box ego_swept = elongated(ego, ego_dx, ego_dy);
          relevant.clear();
          for (int i = 0; i < static_cast<int>(tracks.size()); ++i)
            if (InCollision(ego_swept, elongated(tracks[i].box, tracks[i].dx, tracks[i].dy)))
              relevant.push_back(i);
          for (int step = 0; step < projections && !relevant.empty() && ttc == kInf; ++step) {
            ego.x += ego_dx;
            ego.y += ego_dy;
            for (int i : relevant) {
              tracks[i].box.x += tracks[i].dx;
              tracks[i].box.y += tracks[i].dy;
            }
            for (int i : relevant) {
              if (InCollision(ego, tracks[i].box)) {
                ttc = dt + step * dt;
                break;
              }
            }
          }
        }
      }
      s.min_ttc_s = std::min(s.min_ttc_s, ttc);
      within = within && c.ttc_least_min_s < ttc;
    }
    s.ttc_within_bound = within ? 1.0 : 0.0;
  }

  // --- speed_limit_compliance ---
  {
    double overspeed_sum = 0.0;
    bool violated = false;
    const auto valid = [](const std::optional<double>& v) { return v.has_value() && *v != 0.0; };
    for (int k = 0; k < n; ++k) {
      if (route[k].empty()) continue;  // off lanes: no limit
      double limit = 0.0;
      bool known = true;
      if (!map.IsConnector(route[k][0])) {
        const std::optional<double>& v = map.lane(route[k][0]).speed_limit_mps;
        known = valid(v);
        if (known) limit = *v;
      } else {
        // Connectors: the fastest of the lanes entering and leaving them.
        bool any = false;
        for (int id : route[k]) {
          for (const RouteObjs* edges : {&map.Outgoing(id), &map.Incoming(id)}) {
            for (int e : *edges) {
              const std::optional<double>& v = map.lane(e).speed_limit_mps;
              known = known && valid(v);
              if (valid(v)) limit = any ? std::max(limit, *v) : *v;
              any = true;
            }
          }
        }
        known = known && any;
      }
      if (!known) continue;
      const double over = speed[k] - limit;
      if (over > 0.0) {
        violated = true;
        overspeed_sum += over;
      }
    }
    const double duration = in.ego.back().t_s - in.ego.front().t_s;
    if (!violated || duration <= 0.0) {
      s.speed_limit_compliance = 1.0;
    } else {
      const double dt = duration / (n - 1);
      const double threshold = std::max(c.max_overspeed_mps, 1e-3);
      s.speed_limit_compliance = std::max(0.0, 1.0 - overspeed_sum * dt / (threshold * duration));
    }
  }

  // --- ego_is_comfortable ---
  s.comfortable = Comfortable(in, c);

  s.score = CombineCls(s, c);
  return s;
}

}  // namespace gtrs::metrics
