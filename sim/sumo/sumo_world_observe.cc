#include "sim/sumo/sumo_world_impl.h"

namespace gtrs::sim::internal {
namespace {

core::LightState LightFromChar(char c) {
  switch (c) {
    case 'r':
    case 'u':  // red-yellow: still red
      return core::LightState::kRed;
    case 'y':
    case 'Y':
      return core::LightState::kYellow;
    case 'g':
    case 'G':
    case 's':  // green right-turn arrow (stop first, then go)
      return core::LightState::kGreen;
    default:  // 'o', 'O': off; anything else unknown
      return core::LightState::kUnknown;
  }
}

}  // namespace

SumoWorld::SumoPose SumoWorld::EgoPose() const {
  if (pose_override_) return *pose_override_;
  const sumo::TraCIPosition p = sumo::Vehicle::getPosition(ego_id_);
  return {p.x, p.y, sumo::Vehicle::getAngle(ego_id_)};
}

Snapshot SumoWorld::Observe() const {
  RequireRunning();
  return Guard("Observe", [&] {
    Snapshot s;
    s.time_s = sumo::Simulation::getTime();
    if (!EgoPresent())
      throw SimulatorError("Observe: the ego '" + ego_id_ + "' is not in the simulation at t=" +
                           Text(s.time_s) + " s (arrived or removed)");
    const SumoPose ego = EgoPose();
    const double yaw = NaviDegreesToYaw(ego.angle_deg);
    const Vec2 rear = Behind({ego.x, ego.y}, yaw, ego_front_length_m_);
    s.ego.rear_axle = {rear.x, rear.y, yaw};
    s.ego.vx = sumo::Vehicle::getSpeed(ego_id_);
    s.ego.vy = sumo::Vehicle::getLateralSpeed(ego_id_);
    s.ego.ax = sumo::Vehicle::getAcceleration(ego_id_);
    s.ego.ay = 0.0;
    s.ego.edge = sumo::Vehicle::getRoadID(ego_id_);
    s.ego.lane_index = sumo::Vehicle::getLaneIndex(ego_id_);

    // Sorted ids: the order survives LoadState, which re-creates vehicles.
    std::vector<std::string> vehicles = sumo::Vehicle::getIDList();
    std::sort(vehicles.begin(), vehicles.end());
    for (const std::string& id : vehicles) {
      if (id == ego_id_) continue;
      ObjectSnapshot o;
      o.id = id;
      const std::string vclass = sumo::Vehicle::getVehicleClass(id);
      if ((sumo::Vehicle::getStopState(id) & kStopStateParking) != 0) {
        o.type = core::ObjectType::kStatic;
      } else if (vclass == "pedestrian") {
        o.type = core::ObjectType::kPedestrian;
      } else if (vclass == "bicycle") {
        o.type = core::ObjectType::kBicycle;
      }
      o.length = sumo::Vehicle::getLength(id);
      o.width = sumo::Vehicle::getWidth(id);
      const sumo::TraCIPosition p = sumo::Vehicle::getPosition(id);
      const double heading = NaviDegreesToYaw(sumo::Vehicle::getAngle(id));
      const Vec2 c = Behind({p.x, p.y}, heading, 0.5 * o.length);
      o.center = {c.x, c.y, heading};
      const double v = sumo::Vehicle::getSpeed(id);
      o.vx = v * std::cos(heading);
      o.vy = v * std::sin(heading);
      s.objects.push_back(std::move(o));
    }
    std::vector<std::string> persons = sumo::Person::getIDList();
    std::sort(persons.begin(), persons.end());
    for (const std::string& id : persons) {
      if (!sumo::Person::getVehicle(id).empty()) continue;  // riding: inside that vehicle
      ObjectSnapshot o;
      o.id = id;
      o.type = core::ObjectType::kPedestrian;
      o.length = sumo::Person::getLength(id);
      o.width = sumo::Person::getWidth(id);
      const sumo::TraCIPosition p = sumo::Person::getPosition(id);  // centre, for persons
      const double heading = NaviDegreesToYaw(sumo::Person::getAngle(id));
      o.center = {p.x, p.y, heading};
      const double v = sumo::Person::getSpeed(id);
      o.vx = v * std::cos(heading);
      o.vy = v * std::sin(heading);
      s.objects.push_back(std::move(o));
    }

    for (const SumoNetwork::TrafficLight& tls : network_.traffic_lights()) {
      const std::string state = sumo::TrafficLight::getRedYellowGreenState(tls.id);
      for (size_t i = 0; i < tls.via.size() && i < state.size(); ++i) {
        for (const std::string& via : tls.via[i])
          s.lights.push_back({via, LightFromChar(state[i])});
      }
    }
    return s;
  });
}

core::Map SumoWorld::MapNear(Vec2 center, double radius_m) const {
  if (!std::isfinite(center.x) || !std::isfinite(center.y) || !(radius_m >= 0.0))
    throw core::ProgrammerError("MapNear: centre must be finite and radius >= 0");
  RequireRunning();
  return Guard("MapNear", [&] { return network_.Near(center, radius_m); });
}

std::vector<std::string> SumoWorld::EgoRouteRoadblocks() const {
  RequireRunning();
  return Guard("EgoRouteRoadblocks", [&] {
    const std::vector<std::string> route = sumo::Vehicle::getRoute(ego_id_);
    const int index = std::max(0, sumo::Vehicle::getRouteIndex(ego_id_));
    const std::string road = sumo::Vehicle::getRoadID(ego_id_);
    const auto roadblocks_from = [&](size_t first) {
      std::vector<std::string> out;
      for (size_t k = first; k < route.size(); ++k) {
        out.push_back(route[k]);
        if (k + 1 >= route.size()) break;
        if (const auto* connectors = network_.Connectors(route[k], route[k + 1]))
          out.insert(out.end(), connectors->begin(), connectors->end());
      }
      return out;
    };
    // NAVSIM's routes hold the roadblocks behind the ego too, and PDM-Closed
    // starts its centerline on the lane under the rear axle. SUMO names the
    // road under the front bumper, up to 4 m further on: the route starts one
    // edge back, so the rear axle's lane is always on it.
    if (!IsInternalId(road)) return roadblocks_from(static_cast<size_t>(std::max(0, index - 1)));
    // On a junction the route index names the edge before it, or, for an
    // externally placed ego, already the edge after it: start at the edge
    // before the junction the ego is on.
    std::vector<std::string> out = roadblocks_from(static_cast<size_t>(index));
    if (std::find(out.begin(), out.end(), road) == out.end() && index > 0) {
      std::vector<std::string> back = roadblocks_from(static_cast<size_t>(index - 1));
      if (std::find(back.begin(), back.end(), road) != back.end()) out = std::move(back);
    }
    return out;
  });
}

}  // namespace gtrs::sim::internal
