#include "metrics/route_centerline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "core/error.h"

namespace gtrs::metrics {

namespace {

using core::Lane;
using core::Vec2;

double PolylineLength(const std::vector<Vec2>& pts) {
  double s = 0.0;
  for (size_t i = 1; i < pts.size(); ++i) s += core::Norm(pts[i] - pts[i - 1]);
  return s;
}

bool ContainsClosed(const core::Polygon& poly, Vec2 p) {
  if (core::PolygonContainsStrict(poly, p)) return true;
  // On the boundary also "intersects" (shapely), as NAVSIM's lane query.
  return core::DistanceToPolygon(poly, p) == 0.0;
}

// The on-route lane the ego starts on (AbstractPDMPlanner._get_starting_lane).
const Lane* StartingLane(const core::Scene& scene, const std::vector<const Lane*>& route_lanes) {
  const core::Pose2& ego = scene.ego.pose;
  const Lane* best = nullptr;
  double best_error = std::numeric_limits<double>::infinity();
  for (const Lane* lane : route_lanes) {
    if (lane->centerline.size() < 2 || !ContainsClosed(lane->polygon, {ego.x, ego.y})) continue;
    // Heading of the lane at its centerline point nearest to the rear axle.
    const Path path = Path::FromPoints(lane->centerline);
    size_t nearest = 0;
    double nearest_d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < path.poses().size(); ++i) {
      const double d = std::hypot(path.poses()[i].x - ego.x, path.poses()[i].y - ego.y);
      if (d < nearest_d) {
        nearest_d = d;
        nearest = i;
      }
    }
    const double error =
        std::abs(core::NormalizeAngle(path.poses()[nearest].heading - ego.heading));
    if (error < best_error) {
      best_error = error;
      best = lane;
    }
  }
  if (best) return best;
  // Else the lane holding the box centre, or the one nearest to the box.
  const core::VehicleParams& v = scene.ego.vehicle;
  const double d = v.rear_axle_to_center();
  const Vec2 center{ego.x + d * std::cos(ego.heading), ego.y + d * std::sin(ego.heading)};
  const core::Quad box = core::BoxCorners(center, ego.heading, v.half_length(), v.half_width());
  double closest = std::numeric_limits<double>::infinity();
  for (const Lane* lane : route_lanes) {
    if (lane->centerline.size() < 2) continue;
    if (core::PolygonContainsStrict(lane->polygon, center)) return lane;
    double dist = core::QuadIntersectsPolygon(box, lane->polygon)
                      ? 0.0
                      : std::numeric_limits<double>::infinity();
    for (const Vec2& c : box) dist = std::min(dist, core::DistanceToPolygon(lane->polygon, c));
    if (dist < closest) {
      closest = dist;
      best = lane;
    }
  }
  return best;
}

}  // namespace

RouteCenterline BuildRouteCenterline(const core::Scene& scene, int search_depth,
                                     const std::string& start_lane) {
  // Route roadblocks in order, first occurrence kept (dict.fromkeys).
  std::vector<std::string> blocks;
  std::unordered_set<std::string> seen;
  for (const std::string& id : scene.route.roadblocks)
    if (seen.insert(id).second) blocks.push_back(id);
  std::vector<const Lane*> route_lanes;
  std::unordered_map<std::string, const Lane*> by_id;
  for (const Lane& lane : scene.map.lanes) {
    if (!seen.count(lane.roadblock)) continue;
    route_lanes.push_back(&lane);
    by_id[lane.id] = &lane;
  }
  if (route_lanes.empty())
    throw core::InputError("route", "no lane of the map lies on the route roadblocks");

  RouteCenterline out;
  if (!start_lane.empty()) {
    const auto it = by_id.find(start_lane);
    if (it == by_id.end())
      throw core::InputError("route", "start lane '" + start_lane + "' is not a route lane");
    out.start_lane = it->second;
  } else {
    out.start_lane = StartingLane(scene, route_lanes);
  }
  if (!out.start_lane) throw core::InputError("map.lanes", "no lane of the route has a centerline");
  const auto start_it = std::find(blocks.begin(), blocks.end(), out.start_lane->roadblock);
  const size_t start_idx =
      start_it == blocks.end() ? 0 : static_cast<size_t>(start_it - blocks.begin());
  const size_t end_idx = std::min(blocks.size(), start_idx + static_cast<size_t>(search_depth)) - 1;
  const std::string& target = blocks[end_idx];

  // Dijkstra with NAVSIM's bookkeeping: a frontier scanned for the minimum
  // (ties: the earliest entry), the start at distance 1, depth counted.
  struct Entry {
    const Lane* lane;
    double dist;
    int depth;
  };
  std::vector<Entry> frontier = {{out.start_lane, 1.0, 1}};
  std::unordered_map<std::string, const Lane*> parent = {{out.start_lane->id, nullptr}};
  std::vector<Entry> expanded;
  std::unordered_set<std::string> expanded_ids;
  const Lane* end_lane = out.start_lane;
  while (!frontier.empty()) {
    size_t idx = 0;
    for (size_t i = 1; i < frontier.size(); ++i)
      if (frontier[i].dist < frontier[idx].dist) idx = i;
    const Entry current = frontier[idx];
    frontier.erase(frontier.begin() + static_cast<std::ptrdiff_t>(idx));
    if (current.lane->roadblock == target) {
      end_lane = current.lane;
      out.reached_target = true;
      break;
    }
    expanded.push_back(current);
    expanded_ids.insert(current.lane->id);
    for (const std::string& next_id : current.lane->successors) {
      const auto it = by_id.find(next_id);
      if (it == by_id.end()) continue;
      const Lane* next = it->second;
      const double alt = current.dist + PolylineLength(next->centerline);
      auto in_frontier = std::find_if(frontier.begin(), frontier.end(),
                                      [&](const Entry& e) { return e.lane == next; });
      if (!expanded_ids.count(next->id) && in_frontier == frontier.end()) {
        parent[next->id] = current.lane;
        frontier.push_back({next, alt, current.depth + 1});
      } else if (in_frontier != frontier.end() && alt < in_frontier->dist) {
        parent[next->id] = current.lane;
        in_frontier->dist = alt;
        in_frontier->depth = current.depth + 1;
      }
    }
  }
  if (!out.reached_target && !expanded.empty()) {
    // The deepest expanded lane, the nearest among equals.
    int max_depth = 0;
    for (const Entry& e : expanded) max_depth = std::max(max_depth, e.depth);
    double best = std::numeric_limits<double>::infinity();
    for (const Entry& e : expanded)
      if (e.depth == max_depth && e.dist < best) {
        best = e.dist;
        end_lane = e.lane;
      }
  }
  std::vector<const Lane*> chain;
  for (const Lane* l = end_lane; l; l = parent.at(l->id)) chain.push_back(l);
  std::reverse(chain.begin(), chain.end());
  std::vector<Vec2> points;
  for (const Lane* l : chain) {
    out.lanes.push_back(l->id);
    points.insert(points.end(), l->centerline.begin(), l->centerline.end());
  }
  out.path = Path::FromPoints(points);
  return out;
}

}  // namespace gtrs::metrics
