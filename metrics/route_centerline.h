#pragma once

// PDM-Closed's centerline: from the lane the ego is on, Dijkstra over the
// lanes of the route (edge cost = lane length) to the last roadblock of a
// window of 30 route roadblocks ahead; the lanes' centre polylines joined
// (NAVSIM abstract_pdm_planner.py and graph_search/dijkstra.py).

#include <string>
#include <vector>

#include "core/scene.h"
#include "metrics/path.h"

namespace gtrs::metrics {

struct RouteCenterline {
  Path path;
  std::vector<std::string> lanes;  // lane ids along the path
  const core::Lane* start_lane = nullptr;
  bool reached_target = false;  // false: the path ends at the deepest lane reached
};

// Throws core::InputError when the route has no lanes or no lane has a
// centerline. `start_lane`: a route lane id to start from instead of the
// lane the ego is on (a planner's lane-change path); unknown ids throw.
RouteCenterline BuildRouteCenterline(const core::Scene& scene, int search_depth = 30,
                                     const std::string& start_lane = "");

}  // namespace gtrs::metrics
