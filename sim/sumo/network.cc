#include "sim/sumo/network.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <cstdlib>

#include "scenarios/vehicle_classes.h"
#include "sim/sumo/map_geometry.h"

namespace gtrs::sim::internal {

namespace {

namespace sumo = libsumo;
using core::Vec2;

bool Contains(const std::vector<std::string>& ids, const std::string& id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

// The lane index is the suffix after the last '_' ("A0B0_1" -> 1).
int LaneIndexOf(const std::string& lane_id) {
  const size_t u = lane_id.rfind('_');
  return u == std::string::npos ? 0 : std::atoi(lane_id.c_str() + u + 1);
}

// ":J_12" -> "J": an internal edge is its junction's id, '_', an index.
std::string JunctionOfInternalEdge(const std::string& edge_id) {
  const size_t u = edge_id.rfind('_');
  if (!IsInternalId(edge_id) || u == std::string::npos || u < 1) return "";
  return edge_id.substr(1, u - 1);
}

std::vector<Vec2> ToPoints(const sumo::TraCIPositionVector& shape) {
  std::vector<Vec2> out;
  out.reserve(shape.value.size());
  for (const sumo::TraCIPosition& p : shape.value) out.push_back({p.x, p.y});
  return out;
}

}  // namespace

SumoNetwork SumoNetwork::Read() {
  SumoNetwork net;
  net.ReadLanes();
  net.BuildRoadblocks();
  net.BuildIntersections();
  net.BuildConnections();
  net.ReadLights();
  return net;
}

void SumoNetwork::ReadLanes() {
  std::vector<std::string> ids = sumo::Lane::getIDList();
  std::sort(ids.begin(), ids.end());
  for (const std::string& id : ids) {
    const std::string edge = sumo::Lane::getEdgeID(id);
    edge_of_lane_[id] = edge;
    all_edges_.insert(edge);
    if (!scenarios::IsRoadLane(sumo::Lane::getAllowed(id))) {
      // netconvert names crossings ":<junction>_c<index>" (walking areas "_w").
      const size_t u = edge.rfind('_');
      if (IsInternalId(edge) && u != std::string::npos && edge.compare(u, 2, "_c") == 0) {
        const std::vector<Vec2> line = CleanPolyline(ToPoints(sumo::Lane::getShape(id)));
        if (auto poly = BufferCenterline(line, 0.5 * sumo::Lane::getWidth(id)))
          crosswalks_.push_back({id, std::move(*poly)});
      }
      continue;
    }
    Lane lane;
    lane.id = id;
    lane.edge = edge;
    lane.index = LaneIndexOf(id);
    lane.connector = IsInternalId(id);
    lane.centerline = CleanPolyline(ToPoints(sumo::Lane::getShape(id)));
    lane.width = sumo::Lane::getWidth(id);
    lane.polygon = BufferCenterline(lane.centerline, 0.5 * lane.width);
    for (const Vec2& p : lane.centerline) lane.box.Extend(p);
    for (const sumo::TraCIConnection& link : sumo::Lane::getLinks(id))
      lane.links.emplace_back(link.approachedLane, link.approachedInternal);
    lane_by_id_[id] = lanes_.size();
    lanes_.push_back(std::move(lane));
  }
  // Successors: the internal lane a link runs through, else its target.
  for (Lane& lane : lanes_) {
    for (const auto& [to, via] : lane.links) {
      const std::string& next = via.empty() ? to : via;
      if (lane_by_id_.count(next) && !Contains(lane.successors, next))
        lane.successors.push_back(next);
    }
  }
}

void SumoNetwork::BuildRoadblocks() {
  std::map<std::string, std::vector<size_t>> lanes_of_edge;
  for (size_t i = 0; i < lanes_.size(); ++i) lanes_of_edge[lanes_[i].edge].push_back(i);
  for (auto& [edge_id, members] : lanes_of_edge) {
    std::sort(members.begin(), members.end(),
              [&](size_t a, size_t b) { return lanes_[a].index < lanes_[b].index; });
    std::vector<Vec2> all_points;
    for (size_t i : members)
      if (lanes_[i].polygon)
        all_points.insert(all_points.end(), lanes_[i].polygon->ring.begin(),
                          lanes_[i].polygon->ring.end());
    if (all_points.empty()) continue;  // no lane with an area: no roadblock
    std::optional<core::Polygon> polygon;
    if (members.size() == 1) {
      polygon = lanes_[members[0]].polygon;
    } else {
      // The outer boundaries: the leftmost lane's left side forward, the
      // rightmost lane's right side back.
      const Lane& right = lanes_[members.front()];
      const Lane& left = lanes_[members.back()];
      if (right.centerline.size() >= 2 && left.centerline.size() >= 2) {
        polygon = RingFromBoundaries(OffsetPolyline(left.centerline, 0.5 * left.width),
                                     OffsetPolyline(right.centerline, -0.5 * right.width));
      }
    }
    if (!polygon) {
      std::vector<Vec2> hull = ConvexHull(std::move(all_points));
      if (hull.size() < 3 || SignedArea(hull) == 0.0) continue;
      polygon = core::Polygon(std::move(hull));
    }
    edge_by_id_[edge_id] = edges_.size();
    edges_.push_back({edge_id, IsInternalId(edge_id), std::move(*polygon)});
  }
}

void SumoNetwork::BuildIntersections() {
  // The metrics count only non-connector roadblocks and intersections as
  // drivable, so an intersection must cover every one of its connectors:
  // the convex hull of the junction outline and its connectors' polygons is
  // the simplest shape that surely does (it may take in some kerb at
  // corners).
  std::map<std::string, std::vector<Vec2>> connector_points;
  for (const Lane& lane : lanes_) {
    if (!lane.connector || !lane.polygon) continue;
    const std::string junction = JunctionOfInternalEdge(lane.edge);
    if (junction.empty()) continue;
    auto& pts = connector_points[junction];
    pts.insert(pts.end(), lane.polygon->ring.begin(), lane.polygon->ring.end());
  }
  std::vector<std::string> ids = sumo::Junction::getIDList();
  std::sort(ids.begin(), ids.end());
  for (const std::string& id : ids) {
    if (IsInternalId(id)) continue;  // internal junctions: waiting points inside a junction
    const auto connectors = connector_points.find(id);
    // No road connector: a dead end or a pedestrian-only node.
    if (connectors == connector_points.end()) continue;
    // A degenerate outline (fewer than 3 points, seen on real networks)
    // still gets its connectors' hull: else they lie outside every
    // drivable area.
    std::vector<Vec2> points = ToPoints(sumo::Junction::getShape(id));
    points.insert(points.end(), connectors->second.begin(), connectors->second.end());
    std::vector<Vec2> hull = ConvexHull(std::move(points));
    if (hull.size() < 3 || SignedArea(hull) == 0.0) continue;
    intersections_.push_back({id, core::Polygon(std::move(hull))});
  }
}

void SumoNetwork::BuildConnections() {
  // Between consecutive normal edges through chains of internal lanes: a
  // via lane may lead on to another internal lane (past an internal
  // junction) before the target edge.
  const auto next_lane = [&](const std::string& lane_id) -> std::string {
    const auto it = lane_by_id_.find(lane_id);
    if (it == lane_by_id_.end() || lanes_[it->second].links.empty()) return "";
    const auto& [to, via] = lanes_[it->second].links.front();  // internal lanes have one link
    return via.empty() ? to : via;
  };
  for (const Lane& lane : lanes_) {
    if (lane.connector) continue;
    for (const auto& [to, via] : lane.links) {
      const auto to_edge = edge_of_lane_.find(to);
      if (to_edge == edge_of_lane_.end()) continue;
      std::vector<std::string>& chain = connections_[{lane.edge, to_edge->second}];
      std::string current = via;
      for (int guard = 0; IsInternalId(current) && guard < 64; ++guard) {
        const auto edge = edge_of_lane_.find(current);
        if (edge == edge_of_lane_.end()) break;
        if (!Contains(chain, edge->second)) chain.push_back(edge->second);
        current = next_lane(current);
      }
    }
  }
}

void SumoNetwork::ReadLights() {
  std::vector<std::string> ids = sumo::TrafficLight::getIDList();
  std::sort(ids.begin(), ids.end());
  for (const std::string& id : ids) {
    TrafficLight tls;
    tls.id = id;
    for (const std::vector<sumo::TraCILink>& links : sumo::TrafficLight::getControlledLinks(id)) {
      std::vector<std::string> via;
      for (const sumo::TraCILink& link : links)
        if (!link.viaLane.empty()) via.push_back(link.viaLane);
      tls.via.push_back(std::move(via));
    }
    lights_.push_back(std::move(tls));
  }
}

const std::vector<std::string>* SumoNetwork::Connectors(const std::string& from,
                                                        const std::string& to) const {
  const auto it = connections_.find({from, to});
  return it == connections_.end() ? nullptr : &it->second;
}

core::Map SumoNetwork::Near(Vec2 center, double radius_m) const {
  core::Map map;
  std::vector<size_t> roadblocks;
  std::unordered_set<size_t> seen;
  for (const Lane& lane : lanes_) {
    const auto edge = edge_by_id_.find(lane.edge);
    if (!lane.polygon || edge == edge_by_id_.end()) continue;
    if (lane.box.DistanceTo(center) > radius_m) continue;
    if (DistanceToPolyline(lane.centerline, center) > radius_m) continue;
    core::Lane out;
    out.id = lane.id;
    out.roadblock = lane.edge;
    out.connector = lane.connector;
    out.polygon = *lane.polygon;
    out.centerline = lane.centerline;
    out.speed_limit_mps = sumo::Lane::getMaxSpeed(lane.id);
    out.successors = lane.successors;
    map.lanes.push_back(std::move(out));
    if (seen.insert(edge->second).second) roadblocks.push_back(edge->second);
  }
  for (size_t i : roadblocks)
    map.roadblocks.push_back({edges_[i].id, edges_[i].internal, edges_[i].polygon});
  for (const core::Area& area : intersections_) {
    if (area.polygon.box.DistanceTo(center) > radius_m) continue;
    if (core::DistanceToPolygon(area.polygon, center) > radius_m) continue;
    map.intersections.push_back(area);
  }
  for (const core::Area& area : crosswalks_)
    if (area.polygon.box.DistanceTo(center) <= radius_m) map.crosswalks.push_back(area);
  return map;
}

}  // namespace gtrs::sim::internal
