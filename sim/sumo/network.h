#pragma once

// The static part of a SUMO network as the harness sees it, read once
// through libsumo when a world opens: road lanes with their polygons and
// successors, roadblocks (edges), intersections (junction outlines grown to
// their connectors), the connectors between consecutive edges and each
// traffic light's via lanes, and pedestrian crossings for the renderer. No SUMO types in this
// header.

#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "core/geometry.h"
#include "core/scene.h"

namespace gtrs::sim::internal {

// Internal (junction) lanes, edges and junctions have ids starting with ':'.
inline bool IsInternalId(const std::string& id) { return !id.empty() && id[0] == ':'; }

class SumoNetwork {
 public:
  struct TrafficLight {
    std::string id;
    std::vector<std::vector<std::string>> via;  // per link index: the links' via lanes
  };

  // Reads the network of the running libsumo simulation.
  static SumoNetwork Read();

  // Lanes whose centre line comes within `radius_m` of `center`, their
  // roadblocks, and the intersections within `radius_m`. Speed limits are
  // read live (variable speed signs may change them).
  core::Map Near(core::Vec2 center, double radius_m) const;

  bool HasEdge(const std::string& id) const { return all_edges_.count(id) > 0; }
  bool HasRoadLane(const std::string& lane_id) const { return lane_by_id_.count(lane_id) > 0; }
  // The internal edges a vehicle passes from normal edge `from` to `to`, in
  // driving order; nullptr when no lane of `from` leads to `to`.
  const std::vector<std::string>* Connectors(const std::string& from, const std::string& to) const;
  const std::vector<TrafficLight>& traffic_lights() const { return lights_; }

 private:
  struct Lane {
    std::string id;
    std::string edge;
    int index = 0;
    bool connector = false;
    std::vector<core::Vec2> centerline;
    double width = 0.0;
    std::optional<core::Polygon> polygon;
    core::Aabb box;  // of the centre line
    std::vector<std::string> successors;
    std::vector<std::pair<std::string, std::string>> links;  // (to lane, via lane)
  };
  struct Edge {
    std::string id;
    bool internal = false;
    core::Polygon polygon;
  };

  void ReadLanes();
  void BuildRoadblocks();
  void BuildIntersections();
  void BuildConnections();
  void ReadLights();

  std::vector<Lane> lanes_;  // road lanes, by id
  std::unordered_map<std::string, size_t> lane_by_id_;
  std::unordered_map<std::string, std::string> edge_of_lane_;  // every lane
  std::unordered_set<std::string> all_edges_;                  // every edge, road or not
  std::vector<Edge> edges_;                                    // edges with a road lane, by id
  std::unordered_map<std::string, size_t> edge_by_id_;
  std::vector<core::Area> intersections_;  // by junction id
  std::vector<core::Area> crosswalks_;     // pedestrian crossings, by lane id
  std::map<std::pair<std::string, std::string>, std::vector<std::string>> connections_;
  std::vector<TrafficLight> lights_;
};

}  // namespace gtrs::sim::internal
