#pragma once

// SUMO's lane permissions, read one way everywhere: the suite checker reads
// them from a .net.xml's `allow` / `disallow` attributes, the simulator from
// libsumo's allowed list (empty when every class may use the lane). Both ask
// their question of the same allowed-class list, with the rules below.

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

namespace gtrs::scenarios {

// SUMO 1.15's vehicle classes (sumo.dlr.de/docs/Definition_of_Vehicles,_Vehicle_Types,_and_Routes).
inline const std::vector<std::string>& SumoVehicleClasses() {
  static const std::vector<std::string> kClasses = {
      "private",       "emergency", "authority", "army",     "vip",      "pedestrian", "passenger",
      "hov",           "taxi",      "bus",       "coach",    "delivery", "truck",      "trailer",
      "motorcycle",    "moped",     "bicycle",   "evehicle", "tram",     "rail_urban", "rail",
      "rail_electric", "rail_fast", "ship",      "custom1",  "custom2"};
  return kClasses;
}

// The classes a lane allows, as libsumo lists them: empty when all may use
// it. `allow` wins over `disallow` (SUMO reads one of them); "all" in either
// stands for every class. Null pointers are absent attributes.
inline std::vector<std::string> AllowedClasses(const char* allow, const char* disallow) {
  const auto split = [](const char* text) {
    std::vector<std::string> out;
    std::istringstream in(text ? text : "");
    for (std::string token; in >> token;) out.push_back(token);
    return out;
  };
  const auto has = [](const std::vector<std::string>& list, const std::string& c) {
    return std::find(list.begin(), list.end(), c) != list.end();
  };
  if (allow) {
    std::vector<std::string> allowed = split(allow);
    if (has(allowed, "all")) return {};
    return allowed;
  }
  const std::vector<std::string> banned = split(disallow);
  if (banned.empty()) return {};
  if (has(banned, "all")) return {"ignoring"};  // SUMO's class that no vehicle has
  std::vector<std::string> allowed;
  for (const std::string& c : SumoVehicleClasses())
    if (!has(banned, c)) allowed.push_back(c);
  return allowed;
}

// A lane of the road (part of the map and of the drivable area): some
// motor-road class may use it. Not sidewalks, bike paths, crossings, rails
// or waterways; bus and taxi lanes are road.
inline bool IsRoadLane(const std::vector<std::string>& allowed) {
  static const std::vector<std::string> kRoadClasses = {
      "passenger", "private", "taxi",      "bus",        "coach",   "delivery",
      "truck",     "trailer", "emergency", "motorcycle", "moped",   "evehicle",
      "authority", "army",    "vip",       "hov",        "custom1", "custom2"};
  if (allowed.empty()) return true;
  return std::any_of(allowed.begin(), allowed.end(), [](const std::string& c) {
    return std::find(kRoadClasses.begin(), kRoadClasses.end(), c) != kRoadClasses.end();
  });
}

// The ego (a passenger car) may drive on the lane.
inline bool PassengerCarMayUse(const std::vector<std::string>& allowed) {
  return allowed.empty() || std::find(allowed.begin(), allowed.end(), "passenger") != allowed.end();
}

}  // namespace gtrs::scenarios
