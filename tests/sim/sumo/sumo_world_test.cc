#include "sim/sumo/sumo_world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "core/scene.h"
#include "sim/sumo/map_geometry.h"
#include "sim/sumo/state_file.h"
#include "sim/world.h"
#include "tests/support/test_support.h"

// libsumo holds one simulation per process: every test opens its own world
// and closes it (the unique_ptr) before the next one starts.

namespace gtrs::sim {
namespace {

using core::Vec2;

constexpr double kPi = std::numbers::pi;

std::string Fixture(const std::string& name) {
  return std::string(GTRS_TEST_FIXTURES) + "/sumo/" + name;
}

// The 3 x 3 grid (tools/make_sumo_fixtures.sh): edge A1B1 runs east at
// y = 100, its lanes' centres at y = 95.2 (lane 0) and 98.4 (lane 1), from
// x = 10.4 to 89.6; junction B1 at (100, 100) is signalised and its first
// phase (42 s) is red for A1B1, green for B0B1.
scenarios::Scenario EastScenario() {
  scenarios::Scenario s;
  s.name = "grid_east";
  s.net_file = Fixture("grid3.net.xml");
  s.route_files = {Fixture("grid3.rou.xml")};
  s.seed = 7;
  s.ego.vehicle_id = "ego";
  s.ego.route = {"A1B1", "B1C1"};
  s.ego.depart_s = 0.0;
  s.ego.depart_lane = 0;
  s.ego.depart_pos_m = 20.0;
  s.ego.depart_speed_mps = 5.0;
  s.t0_s = 2.0;
  return s;
}

Vec2 Midpoint(const std::vector<Vec2>& line) {
  double total = 0.0;
  for (size_t i = 1; i < line.size(); ++i) total += core::Norm(line[i] - line[i - 1]);
  double left = 0.5 * total;
  for (size_t i = 1; i < line.size(); ++i) {
    const double seg = core::Norm(line[i] - line[i - 1]);
    if (left <= seg && seg > 0.0) return line[i - 1] + (left / seg) * (line[i] - line[i - 1]);
    left -= seg;
  }
  return line.back();
}

double Area(const std::vector<Vec2>& ring) {
  double twice = 0.0;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++)
    twice += ring[j].x * ring[i].y - ring[i].x * ring[j].y;
  return 0.5 * twice;
}

// Independent of the backend's own check: no two non-adjacent edges meet.
bool Simple(const std::vector<Vec2>& r) {
  const size_t n = r.size();
  if (n < 3) return false;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      if (core::SegmentsIntersect(r[i], r[(i + 1) % n], r[j], r[(j + 1) % n])) return false;
    }
  return true;
}

void ExpectValidPolygon(const core::Polygon& p, const std::string& what) {
  EXPECT_GE(p.ring.size(), 3u) << what;
  EXPECT_NE(Area(p.ring), 0.0) << what;
  EXPECT_TRUE(Simple(p.ring)) << what;
}

const core::Lane* FindLane(const core::Map& map, const std::string& id) {
  for (const core::Lane& l : map.lanes)
    if (l.id == id) return &l;
  return nullptr;
}

const ObjectSnapshot* FindObject(const Snapshot& s, const std::string& id) {
  for (const ObjectSnapshot& o : s.objects)
    if (o.id == id) return &o;
  return nullptr;
}

std::map<std::string, core::LightState> Lights(const Snapshot& s) {
  std::map<std::string, core::LightState> out;
  for (const LightSnapshot& l : s.lights) out[l.connector] = l.state;
  return out;
}

// Bit-identical snapshots, except persons within `person_tol_m` (SUMO 1.15
// writes pedestrian states with 6 significant digits).
void ExpectSameSnapshot(const Snapshot& a, const Snapshot& b, double person_tol_m,
                        const std::string& what) {
  EXPECT_EQ(a.time_s, b.time_s) << what;
  EXPECT_EQ(a.ego.rear_axle.x, b.ego.rear_axle.x) << what;
  EXPECT_EQ(a.ego.rear_axle.y, b.ego.rear_axle.y) << what;
  EXPECT_EQ(a.ego.rear_axle.heading, b.ego.rear_axle.heading) << what;
  EXPECT_EQ(a.ego.vx, b.ego.vx) << what;
  EXPECT_EQ(a.ego.vy, b.ego.vy) << what;
  EXPECT_EQ(a.ego.ax, b.ego.ax) << what;
  EXPECT_EQ(a.ego.edge, b.ego.edge) << what;
  EXPECT_EQ(a.ego.lane_index, b.ego.lane_index) << what;
  ASSERT_EQ(a.objects.size(), b.objects.size()) << what;
  for (size_t i = 0; i < a.objects.size(); ++i) {
    const ObjectSnapshot& p = a.objects[i];
    const ObjectSnapshot& q = b.objects[i];
    ASSERT_EQ(p.id, q.id) << what;
    EXPECT_EQ(p.type, q.type) << what << " " << p.id;
    EXPECT_EQ(p.length, q.length) << what << " " << p.id;
    EXPECT_EQ(p.width, q.width) << what << " " << p.id;
    if (p.type == core::ObjectType::kPedestrian && person_tol_m > 0.0) {
      EXPECT_NEAR(p.center.x, q.center.x, person_tol_m) << what << " " << p.id;
      EXPECT_NEAR(p.center.y, q.center.y, person_tol_m) << what << " " << p.id;
      continue;
    }
    EXPECT_EQ(p.center.x, q.center.x) << what << " " << p.id;
    EXPECT_EQ(p.center.y, q.center.y) << what << " " << p.id;
    EXPECT_EQ(p.center.heading, q.center.heading) << what << " " << p.id;
    EXPECT_EQ(p.vx, q.vx) << what << " " << p.id;
    EXPECT_EQ(p.vy, q.vy) << what << " " << p.id;
  }
  ASSERT_EQ(a.lights.size(), b.lights.size()) << what;
  for (size_t i = 0; i < a.lights.size(); ++i) {
    EXPECT_EQ(a.lights[i].connector, b.lights[i].connector) << what;
    EXPECT_EQ(a.lights[i].state, b.lights[i].state) << what;
  }
}

// Deterministic external commands: drive east along A1B1's lane 0, drifting
// left and turning slightly.
core::Pose2 CommandPose(const core::Pose2& start, int k) {
  return {start.x + 0.7 * (k + 1), start.y + 0.02 * (k + 1), 0.01 * (k + 1)};
}

TEST(SumoWorldTest, RunsToT0AndReportsTheEgoOnItsLane) {
  auto world = OpenSumoWorld(EastScenario());
  EXPECT_EQ(world->time_s(), 2.0);
  const Snapshot s = world->Observe();
  EXPECT_EQ(s.time_s, 2.0);
  EXPECT_EQ(s.ego.edge, "A1B1");
  EXPECT_EQ(s.ego.lane_index, 0);
  EXPECT_NEAR(s.ego.rear_axle.heading, 0.0, 1e-12);
  EXPECT_GT(s.ego.vx, 0.0);
  EXPECT_EQ(s.ego.vy, 0.0);
  EXPECT_EQ(s.ego.ay, 0.0);
  // Departed with its front bumper at 20 m along the lane (x = 30.4) at
  // 5 m/s, 2 s ago: it has moved on by more than 5 m since.
  EXPECT_GT(s.ego.rear_axle.x, 30.4 - 4.049 + 5.0);
  EXPECT_EQ(FindObject(s, "ego"), nullptr);

  const core::Map map = world->MapNear({s.ego.rear_axle.x, s.ego.rear_axle.y}, 30.0);
  const core::Lane* lane = FindLane(map, "A1B1_0");
  ASSERT_NE(lane, nullptr);
  ASSERT_EQ(lane->centerline.size(), 2u);
  EXPECT_NEAR(s.ego.rear_axle.y, lane->centerline[0].y, 1e-9);
  EXPECT_NEAR(lane->centerline[0].y, 95.2, 1e-9);
}

TEST(SumoWorldTest, ReportsRoadUsersByTypeWithBoxCentres) {
  auto world = OpenSumoWorld(EastScenario());
  const Snapshot s = world->Observe();
  std::map<std::string, core::ObjectType> types;
  for (const ObjectSnapshot& o : s.objects) types[o.id] = o.type;
  EXPECT_EQ(types.at("car_ahead"), core::ObjectType::kVehicle);
  EXPECT_EQ(types.at("car_north"), core::ObjectType::kVehicle);
  EXPECT_EQ(types.at("bike0"), core::ObjectType::kBicycle);
  EXPECT_EQ(types.at("ped0"), core::ObjectType::kPedestrian);
  EXPECT_EQ(types.count("late_car"), 0u);  // departs at 4 s
  // car_ahead drives east on A1B1 lane 1: heading 0, centre on y = 98.4,
  // velocity along +x.
  const ObjectSnapshot* car = FindObject(s, "car_ahead");
  ASSERT_NE(car, nullptr);
  EXPECT_EQ(car->length, 4.5);
  EXPECT_EQ(car->width, 1.8);
  EXPECT_NEAR(car->center.heading, 0.0, 1e-12);
  EXPECT_NEAR(car->center.y, 98.4, 1e-9);
  EXPECT_GT(car->vx, 0.0);
  EXPECT_NEAR(car->vy, 0.0, 1e-12);
  // car_north drives north on B0B1: heading pi/2.
  const ObjectSnapshot* north = FindObject(s, "car_north");
  ASSERT_NE(north, nullptr);
  EXPECT_NEAR(north->center.heading, kPi / 2, 1e-12);
  EXPECT_GT(north->vy, 0.0);
}

TEST(SumoWorldTest, DemandEgoRearAxleIsItsFrontLengthBehindTheFrontBumper) {
  scenarios::Scenario sc = EastScenario();
  sc.name = "grid_demand_ego";
  sc.ego = {};
  sc.ego.vehicle_id = "stop_ego";
  sc.t0_s = 20.0;
  auto world = OpenSumoWorld(sc);
  const Snapshot s = world->Observe();
  // stop_ego waits with its front bumper at 40 m along A2B2_0: (46.4, 195.2),
  // heading east (SUMO stops within a few 1e-5 m of the stop position). It
  // keeps its 4.5 m; the rear axle is as far back as on a Pacifica scaled
  // to that length.
  EXPECT_EQ(s.ego.edge, "A2B2");
  EXPECT_EQ(s.ego.vx, 0.0);
  EXPECT_NEAR(s.ego.rear_axle.x, 46.4 - 4.5 * (4.049 / 5.176), 1e-3);
  EXPECT_NEAR(s.ego.rear_axle.y, 195.2, 1e-9);
  EXPECT_NEAR(s.ego.rear_axle.heading, 0.0, 1e-12);
  // parked0 parks with its front bumper at 62 m along B1A1_0 (westbound,
  // from x = 89.6): front x = 27.6, box centre half its 4.5 m behind.
  const ObjectSnapshot* parked = FindObject(s, "parked0");
  ASSERT_NE(parked, nullptr);
  EXPECT_EQ(parked->type, core::ObjectType::kStatic);
  EXPECT_NEAR(parked->center.x, 27.6 + 2.25, 1e-3);
  EXPECT_NEAR(std::abs(core::NormalizeAngle(parked->center.heading - kPi)), 0.0, 1e-12);
  EXPECT_EQ(parked->vx, 0.0);
}

TEST(SumoWorldTest, MapNearGivesValidLanesRoadblocksAndIntersections) {
  auto world = OpenSumoWorld(EastScenario());
  const Snapshot s = world->Observe();
  const Vec2 ego{s.ego.rear_axle.x, s.ego.rear_axle.y};

  // Near the ego: its lanes, not the far corner of the grid.
  const core::Map near = world->MapNear(ego, 80.0);
  EXPECT_NE(FindLane(near, "A1B1_0"), nullptr);
  EXPECT_NE(FindLane(near, ":B1_16_0"), nullptr);
  EXPECT_EQ(FindLane(near, "B0C0_0"), nullptr);
  EXPECT_EQ(FindLane(near, "C2C1_0"), nullptr);

  const core::Map map = world->MapNear(ego, 1000.0);  // the whole grid
  EXPECT_EQ(map.intersections.size(), 9u);            // A0 ... C2
  std::map<std::string, const core::Roadblock*> roadblocks;
  for (const core::Roadblock& r : map.roadblocks) {
    EXPECT_TRUE(roadblocks.emplace(r.id, &r).second) << "duplicate roadblock " << r.id;
    EXPECT_EQ(r.connector, r.id[0] == ':') << r.id;
    ExpectValidPolygon(r.polygon, "roadblock " + r.id);
  }
  int connectors = 0;
  for (const core::Lane& lane : map.lanes) {
    ExpectValidPolygon(lane.polygon, "lane " + lane.id);
    EXPECT_EQ(lane.connector, lane.id[0] == ':') << lane.id;
    ASSERT_GE(lane.centerline.size(), 2u) << lane.id;
    const Vec2 mid = Midpoint(lane.centerline);
    EXPECT_TRUE(core::PolygonContainsStrict(lane.polygon, mid)) << lane.id;
    ASSERT_TRUE(roadblocks.count(lane.roadblock)) << lane.id << " names " << lane.roadblock;
    EXPECT_TRUE(core::PolygonContainsStrict(roadblocks.at(lane.roadblock)->polygon, mid))
        << lane.id;
    ASSERT_TRUE(lane.speed_limit_mps.has_value());
    if (!lane.connector) {
      EXPECT_NEAR(*lane.speed_limit_mps, 13.89, 1e-9) << lane.id;
      continue;
    }
    // Turns carry netconvert's curve speeds.
    EXPECT_GT(*lane.speed_limit_mps, 0.0) << lane.id;
    EXPECT_LE(*lane.speed_limit_mps, 13.89 + 1e-9) << lane.id;
    ++connectors;
    // Connectors lie inside an intersection (the drivable area of the
    // metrics holds no connector roadblock).
    bool inside = false;
    for (const core::Area& a : map.intersections)
      inside = inside || core::PolygonContainsStrict(a.polygon, mid);
    EXPECT_TRUE(inside) << lane.id;
  }
  EXPECT_GT(connectors, 50);
  for (const core::Area& a : map.intersections)
    ExpectValidPolygon(a.polygon, "intersection " + a.id);

  // Successors: the via lanes of A1B1_0's links; an internal lane leads on
  // to the internal lane past its internal junction.
  const core::Lane* a1b1 = FindLane(map, "A1B1_0");
  ASSERT_NE(a1b1, nullptr);
  EXPECT_EQ(a1b1->roadblock, "A1B1");
  EXPECT_EQ(std::set<std::string>(a1b1->successors.begin(), a1b1->successors.end()),
            (std::set<std::string>{":B1_15_0", ":B1_16_0"}));
  const core::Lane* left_turn = FindLane(map, ":B1_18_0");
  ASSERT_NE(left_turn, nullptr);
  EXPECT_EQ(left_turn->roadblock, ":B1_18");
  EXPECT_EQ(left_turn->successors, (std::vector<std::string>{":B1_26_0"}));
  EXPECT_EQ(FindLane(map, ":B1_26_0")->successors, (std::vector<std::string>{"B1B2_1"}));
}

TEST(SumoWorldTest, RedLightsMapToTheirViaLanes) {
  auto world = OpenSumoWorld(EastScenario());
  const Snapshot s = world->Observe();
  const core::Map map = world->MapNear({100.0, 100.0}, 1000.0);
  const auto lights = Lights(s);
  EXPECT_EQ(lights.size(), s.lights.size()) << "a via lane listed twice";
  for (const LightSnapshot& l : s.lights) {
    const core::Lane* lane = FindLane(map, l.connector);
    ASSERT_NE(lane, nullptr) << l.connector;
    EXPECT_TRUE(lane->connector) << l.connector;
  }
  // At t = 2 s B1 shows red to A1B1 (west) and green to B0B1 (south).
  for (const std::string from : {"A1B1_0", "A1B1_1"}) {
    for (const std::string& via : FindLane(map, from)->successors) {
      ASSERT_TRUE(lights.count(via)) << via;
      EXPECT_EQ(lights.at(via), core::LightState::kRed) << via;
    }
  }
  for (const std::string from : {"B0B1_0", "B0B1_1"}) {
    for (const std::string& via : FindLane(map, from)->successors) {
      ASSERT_TRUE(lights.count(via)) << via;
      EXPECT_EQ(lights.at(via), core::LightState::kGreen) << via;
    }
  }
  // A0 is an unsignalised corner: none of its connectors has a light.
  EXPECT_EQ(lights.count(":A0_0_0"), 0u);
}

TEST(SumoWorldTest, SetEgoExternalPutsTheEgoAtTheRequestedPose) {
  auto world = OpenSumoWorld(EastScenario());
  const Snapshot s0 = world->Observe();
  const core::Pose2 start = s0.ego.rear_axle;
  for (int k = 0; k < 10; ++k) {
    const core::Pose2 target = CommandPose(start, k);
    world->SetEgoExternal(target, 6.0 + 0.1 * k);
    if (k == 0) {
      // Applied at the next step, not before.
      EXPECT_EQ(world->Observe().ego.rear_axle.x, start.x);
    }
    world->Step();
    const Snapshot s = world->Observe();
    EXPECT_NEAR(s.time_s, 2.1 + 0.1 * k, 1e-9);
    EXPECT_NEAR(s.ego.rear_axle.x, target.x, 1e-6) << k;
    EXPECT_NEAR(s.ego.rear_axle.y, target.y, 1e-6) << k;
    EXPECT_NEAR(s.ego.rear_axle.heading, target.heading, 1e-9) << k;
    EXPECT_NEAR(s.ego.vx, 6.0 + 0.1 * k, 1e-9) << k;
    EXPECT_EQ(s.ego.edge, "A1B1");
  }
  // Still on its route.
  EXPECT_EQ(world->EgoRouteRoadblocks(), (std::vector<std::string>{"A1B1", ":B1_16", "B1C1"}));
  // Back to SUMO's driver: it moves on by itself.
  world->SetEgoExpert();
  const double x = world->Observe().ego.rear_axle.x;
  for (int k = 0; k < 5; ++k) world->Step();
  EXPECT_GT(world->Observe().ego.rear_axle.x, x + 1.0);
}

TEST(SumoWorldTest, TheFrontBumperIs4049mAheadOfTheRearAxle) {
  // SUMO maps the ego by its front bumper: A1B1's lanes end at x = 89.6,
  // where junction B1's connector :B1_16_0 begins.
  auto world = OpenSumoWorld(EastScenario());
  world->SetEgoExternal({89.6 - 4.049 - 0.3, 95.2, 0.0}, 0.0);
  world->Step();
  EXPECT_EQ(world->Observe().ego.edge, "A1B1");
  world->SetEgoExternal({89.6 - 4.049 + 0.3, 95.2, 0.0}, 0.0);
  world->Step();
  EXPECT_EQ(world->Observe().ego.edge, ":B1_16");
}

TEST(SumoWorldTest, RejectsNonFiniteCommands) {
  auto world = OpenSumoWorld(EastScenario());
  EXPECT_THROW(world->SetEgoExternal({NAN, 0.0, 0.0}, 1.0), core::ProgrammerError);
  EXPECT_THROW(world->SetEgoExternal({0.0, 0.0, 0.0}, INFINITY), core::ProgrammerError);
}

TEST(SumoWorldTest, EgoRouteRoadblocksIncludeTheConnectorsBetweenEdges) {
  {
    auto world = OpenSumoWorld(EastScenario());
    EXPECT_EQ(world->EgoRouteRoadblocks(), (std::vector<std::string>{"A1B1", ":B1_16", "B1C1"}));
    // Placed on the junction (front bumper at x = 100 on :B1_16_0), the
    // route still starts at the edge before it: the rear axle may be there.
    world->SetEgoExternal({100.0 - 4.049, 95.2, 0.0}, 3.0);
    world->Step();
    EXPECT_EQ(world->Observe().ego.edge, ":B1_16");
    EXPECT_EQ(world->EgoRouteRoadblocks(), (std::vector<std::string>{"A1B1", ":B1_16", "B1C1"}));
    // Front bumper on B1C1 (it begins at x = 110.4), rear axle still on the
    // connector: the route starts one edge back, so the rear axle's lane is on it.
    world->SetEgoExternal({111.0 - 4.049, 95.2, 0.0}, 3.0);
    world->Step();
    EXPECT_EQ(world->Observe().ego.edge, "B1C1");
    EXPECT_EQ(world->EgoRouteRoadblocks(), (std::vector<std::string>{"A1B1", ":B1_16", "B1C1"}));
  }
  {
    // A left turn passes an internal junction: two connector roadblocks.
    scenarios::Scenario sc = EastScenario();
    sc.name = "grid_left";
    sc.ego.route = {"A1B1", "B1B2"};
    sc.ego.depart_lane = 1;
    auto world = OpenSumoWorld(sc);
    EXPECT_EQ(world->EgoRouteRoadblocks(),
              (std::vector<std::string>{"A1B1", ":B1_18", ":B1_26", "B1B2"}));
  }
}

TEST(SumoWorldTest, AnExternalEgoCuttingAJunctionCornerKeepsItsRoute) {
  // A left turn A1B1 -> B1B2 driven on a tighter arc than SUMO's connector
  // (:B1_18, :B1_26): the pose lies nearer other connectors of junction B1,
  // but the ego's route, its connectors and where it ends must stay.
  scenarios::Scenario sc = EastScenario();
  sc.name = "grid_left_cut";
  sc.ego.route = {"A1B1", "B1B2"};
  sc.ego.depart_lane = 1;
  auto world = OpenSumoWorld(sc);
  const core::Vec2 centre{84.0,
                          111.0};  // arc from (84, 98.4) heading east to (96.6, 111) heading north
  const double radius = 12.6;
  bool on_connector = false;
  for (int k = 0; k <= 30; ++k) {
    const double a = -std::numbers::pi / 2 + (std::numbers::pi / 2) * k / 30.0;
    const core::Pose2 rear{centre.x + radius * std::cos(a), centre.y + radius * std::sin(a),
                           a + std::numbers::pi / 2};
    world->SetEgoExternal(rear, 4.0);
    world->Step();
    const Snapshot s = world->Observe();
    const std::vector<std::string> route = world->EgoRouteRoadblocks();
    ASSERT_FALSE(route.empty()) << k;
    EXPECT_EQ(route.back(), "B1B2") << "step " << k << " on " << s.ego.edge;
    if (s.ego.edge.rfind(":", 0) == 0) {
      on_connector = true;
      // On a connector, the route starts at the edge before the junction
      // and holds the connector.
      EXPECT_EQ(route.front(), "A1B1") << k;
      EXPECT_NE(std::find(route.begin(), route.end(), s.ego.edge), route.end()) << k;
      EXPECT_TRUE(s.ego.edge == ":B1_18" || s.ego.edge == ":B1_26") << s.ego.edge;
    }
  }
  EXPECT_TRUE(on_connector);
}

class SumoStateTest : public testing::TempDirTest {};

TEST_F(SumoStateTest, SaveAndLoadStateRoundTripsExactly) {
  auto world = OpenSumoWorld(EastScenario());
  for (int k = 0; k < 5; ++k) world->Step();
  const Snapshot saved = world->Observe();
  const std::string path = Temp("state.xml");
  world->SaveState(path);
  std::vector<Snapshot> first;
  for (int k = 0; k < 20; ++k) {
    world->Step();
    first.push_back(world->Observe());
  }
  world->LoadState(path);
  EXPECT_EQ(world->time_s(), saved.time_s);
  ExpectSameSnapshot(saved, world->Observe(), 0.0, "right after LoadState");
  for (int k = 0; k < 20; ++k) {
    world->Step();
    ExpectSameSnapshot(first[k], world->Observe(), 0.0, "step " + std::to_string(k));
  }
  // late_car departed (t = 4 s) in both passes, once.
  EXPECT_NE(FindObject(first.back(), "late_car"), nullptr);
}

TEST_F(SumoStateTest, SaveAndLoadStateKeepTheExternalEgo) {
  auto world = OpenSumoWorld(EastScenario());
  const core::Pose2 start = world->Observe().ego.rear_axle;
  for (int k = 0; k < 3; ++k) {
    world->SetEgoExternal(CommandPose(start, k), 5.0);
    world->Step();
  }
  // Saved with a command pending, and the ego off its lane's centre line.
  world->SetEgoExternal(CommandPose(start, 3), 5.5);
  const Snapshot saved = world->Observe();
  const std::string path = Temp("external.xml");
  world->SaveState(path);
  std::vector<Snapshot> first;
  for (int k = 4; k < 20; ++k) {
    world->Step();
    first.push_back(world->Observe());
    if (k % 4 != 0) world->SetEgoExternal(CommandPose(start, k), 5.5 + 0.05 * k);
  }
  world->LoadState(path);
  ExpectSameSnapshot(saved, world->Observe(), 0.0, "right after LoadState");
  for (int k = 4; k < 20; ++k) {
    world->Step();
    ExpectSameSnapshot(first[k - 4], world->Observe(), 0.0, "step " + std::to_string(k));
    if (k % 4 != 0) world->SetEgoExternal(CommandPose(start, k), 5.5 + 0.05 * k);
  }
  // Handing back after a load restores SUMO's driver.
  world->SetEgoExpert();
  world->Step();
  EXPECT_EQ(world->Observe().ego.edge, "A1B1");
}

TEST_F(SumoStateTest, StatesChainAcrossLoads) {
  auto world = OpenSumoWorld(EastScenario());
  for (int k = 0; k < 3; ++k) world->Step();
  world->SaveState(Temp("a.xml"));
  for (int k = 0; k < 4; ++k) world->Step();
  world->LoadState(Temp("a.xml"));
  world->SetEgoExternal(world->Observe().ego.rear_axle, 4.0);
  for (int k = 0; k < 4; ++k) world->Step();
  world->SaveState(Temp("b.xml"));  // holds the steps before the first load too
  std::vector<Snapshot> first;
  for (int k = 0; k < 10; ++k) {
    world->Step();
    first.push_back(world->Observe());
  }
  world->LoadState(Temp("b.xml"));
  EXPECT_NEAR(world->time_s(), 2.7, 1e-9);
  for (int k = 0; k < 10; ++k) {
    world->Step();
    ExpectSameSnapshot(first[k], world->Observe(), 0.0, "step " + std::to_string(k));
  }
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST_F(SumoStateTest, BareSumoSnapshotsLoadWithTheEgoControl) {
  // A state file without the harness' replay log (e.g. cut off, or saved
  // after loading such a file) goes through SUMO's own loader.
  auto world = OpenSumoWorld(EastScenario());
  const core::Pose2 start = world->Observe().ego.rear_axle;
  for (int k = 0; k < 3; ++k) {
    world->SetEgoExternal(CommandPose(start, k), 5.0);
    world->Step();
  }
  world->SetEgoExternal(CommandPose(start, 3), 5.5);  // pending
  const Snapshot saved = world->Observe();
  world->SaveState(Temp("full.xml"));
  const std::string text = ReadAll(Temp("full.xml"));
  const size_t log = text.rfind("<!-- gtrs-replay/1");
  ASSERT_NE(log, std::string::npos);
  std::ofstream(Temp("bare.xml")) << text.substr(0, log);
  std::vector<Snapshot> first;
  for (int k = 4; k < 12; ++k) {
    world->Step();
    first.push_back(world->Observe());
    if (k % 3 != 0) world->SetEgoExternal(CommandPose(start, k), 5.5);
  }
  world->LoadState(Temp("bare.xml"));
  // SUMO 1.15 writes pedestrians with 6 significant digits: persons within
  // 0.1 mm, vehicles exact on this network.
  ExpectSameSnapshot(saved, world->Observe(), 1e-4, "right after LoadState");
  for (int k = 4; k < 12; ++k) {
    world->Step();
    ExpectSameSnapshot(first[k - 4], world->Observe(), 1e-4, "step " + std::to_string(k));
    if (k % 3 != 0) world->SetEgoExternal(CommandPose(start, k), 5.5);
  }
}

TEST_F(SumoStateTest, RefusesStatesOfAnotherScenario) {
  {
    auto world = OpenSumoWorld(EastScenario());
    world->SaveState(Temp("east.xml"));
  }
  scenarios::Scenario other = EastScenario();
  other.seed = 9;
  auto world = OpenSumoWorld(other);
  EXPECT_THROW(world->LoadState(Temp("east.xml")), SimulatorError);
  EXPECT_THROW(world->SaveState(Temp("x.xml.gz")), core::ProgrammerError);
}

TEST_F(SumoStateTest, LoadStateOfAMissingFileThrows) {
  auto world = OpenSumoWorld(EastScenario());
  EXPECT_THROW(world->LoadState(Temp("nothing.xml")), SimulatorError);
  world->Step();  // still running
}

TEST(SumoWorldTest, UnknownOrUnconnectedEgoEdgesNameTheScenarioAndField) {
  scenarios::Scenario sc = EastScenario();
  sc.ego.route = {"A1B1", "nope"};
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "grid_east: ego.route[1]",
                            {"unknown edge", "nope"});
  sc.ego.route = {"A1B1", "A0B0"};
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "grid_east: ego.route[1]",
                            {"no connection", "A1B1", "A0B0"});
  sc.ego.route = {"A1B1", "B1C1"};
  sc.ego.depart_lane = 2;
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "grid_east: ego.depart_lane",
                            {"no road lane 2"});
  sc.ego.depart_lane = 0;
  sc.ego.depart_pos_m = 100.0;
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "grid_east: ego.depart_pos_m", {"A1B1_0"});
  sc = EastScenario();
  sc.net_file = Fixture("missing.net.xml");
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "grid_east: net_file", {"missing.net.xml"});
  // After all that a world still opens.
  EXPECT_NE(OpenSumoWorld(EastScenario()), nullptr);
}

TEST(SumoWorldTest, AnEgoNotDrivingAtTheHandoverIsRefused) {
  scenarios::Scenario sc = EastScenario();
  sc.ego.depart_s = sc.t0_s + 1.0;  // departs after the handover
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "grid_east: t0_s", {"has not departed"});
  sc = EastScenario();
  sc.ego = {};
  sc.ego.vehicle_id = "late_car";  // departs at 4 s
  sc.t0_s = 3.0;
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "grid_east: t0_s", {"has not departed"});
  sc.ego.vehicle_id = "nobody";
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "grid_east: ego.vehicle_id", {"nobody"});
  sc = EastScenario();
  sc.t0_s = 2.05;
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "grid_east: t0_s", {"multiple"});
  sc.t0_s = -1.0;
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "grid_east: t0_s", {">= 0"});
  // A one-edge route ends (the ego arrives) some 7 s after departure.
  sc = EastScenario();
  sc.ego.route = {"A1B1"};
  sc.t0_s = 20.0;
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "grid_east: t0_s", {"left the network"});
}

TEST_F(SumoStateTest, SumoErrorsBecomeSimulatorErrorsWithSumosMessage) {
  std::ofstream(Temp("broken.rou.xml"))
      << "<routes>\n  <vehicle id=\"v\" depart=\"0\" route=\"nowhere\"/>\n</routes>\n";
  scenarios::Scenario sc = EastScenario();
  sc.route_files = {Temp("broken.rou.xml")};
  try {
    OpenSumoWorld(sc);
    ADD_FAILURE() << "no SimulatorError";
  } catch (const SimulatorError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("grid_east"), std::string::npos) << message;
    EXPECT_NE(message.find("nowhere"), std::string::npos) << message;
  }
  EXPECT_NE(OpenSumoWorld(EastScenario()), nullptr);  // the slot is free again
}

TEST(SumoWorldTest, OnlyOneWorldPerProcess) {
  auto first = OpenSumoWorld(EastScenario());
  EXPECT_THROW(OpenSumoWorld(EastScenario()), SimulatorError);
  first->Step();  // the first is unharmed
  first.reset();
  auto second = OpenSumoWorld(EastScenario());
  EXPECT_EQ(second->time_s(), 2.0);
}

std::vector<Snapshot> RunSteps(const scenarios::Scenario& sc, int steps) {
  auto world = OpenSumoWorld(sc);
  std::vector<Snapshot> out{world->Observe()};
  for (int k = 0; k < steps; ++k) {
    world->Step();
    out.push_back(world->Observe());
  }
  return out;
}

TEST(SumoWorldTest, SameScenarioAndSeedGiveBitIdenticalRuns) {
  const std::vector<Snapshot> a = RunSteps(EastScenario(), 40);
  const std::vector<Snapshot> b = RunSteps(EastScenario(), 40);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k)
    ExpectSameSnapshot(a[k], b[k], 0.0, "step " + std::to_string(k));
  // Another seed, other driver imperfections (sigma 0.5).
  scenarios::Scenario other = EastScenario();
  other.seed = 8;
  const std::vector<Snapshot> c = RunSteps(other, 40);
  bool differs = false;
  for (size_t i = 0; i < c.back().objects.size() && i < a.back().objects.size(); ++i)
    differs = differs || c.back().objects[i].center.x != a.back().objects[i].center.x ||
              c.back().objects[i].center.y != a.back().objects[i].center.y;
  EXPECT_TRUE(differs);
}

TEST(SumoWorldTest, SidewalksAndCrossingsStayOutOfTheDrivingMap) {
  // walk2: every edge has a sidewalk as lane 0 and the road as lane 1.
  scenarios::Scenario sc;
  sc.name = "walk";
  sc.net_file = Fixture("walk2.net.xml");
  sc.route_files = {Fixture("walk2.rou.xml")};
  sc.ego.route = {"A0B0", "B0B1"};
  sc.ego.depart_lane = 0;
  sc.ego.depart_pos_m = 10.0;
  sc.t0_s = 2.0;
  testing::ExpectInputError([&] { OpenSumoWorld(sc); }, "walk: ego.depart_lane",
                            {"no road lane 0"});
  sc.ego.depart_lane = 1;
  auto world = OpenSumoWorld(sc);
  const Snapshot s = world->Observe();
  EXPECT_EQ(s.ego.lane_index, 1);
  const ObjectSnapshot* walker = FindObject(s, "walker");
  ASSERT_NE(walker, nullptr);
  EXPECT_EQ(walker->type, core::ObjectType::kPedestrian);
  const core::Map map = world->MapNear({40.0, 40.0}, 500.0);
  for (const core::Lane& lane : map.lanes) {
    EXPECT_EQ(lane.id.back(), lane.connector ? '0' : '1') << lane.id;
    EXPECT_EQ(lane.id.find("_c"), std::string::npos) << lane.id;
    EXPECT_EQ(lane.id.find("_w"), std::string::npos) << lane.id;
  }
  EXPECT_NE(FindLane(map, "A0B0_1"), nullptr);
  EXPECT_EQ(FindLane(map, "A0B0_0"), nullptr);
  // One road lane: the roadblock is that lane's area, not the sidewalk's.
  for (const core::Roadblock& r : map.roadblocks) {
    if (r.id != "A0B0") continue;
    EXPECT_EQ(r.polygon.ring.size(), FindLane(map, "A0B0_1")->polygon.ring.size());
    EXPECT_NEAR(r.polygon.box.max_y - r.polygon.box.min_y, 3.2, 1e-9);
  }
  EXPECT_EQ(map.intersections.size(), 4u);
}

// The state-file helpers on their own.

TEST(SumoStateFileTest, ReadsAndShiftsGeneratorCounts) {
  const std::string xml =
      "<snapshot time=\"1.00\">\n  <rngState default=\"26\" routeHandler=\"16\" device=\"0\">\n"
      "    <rngLane index=\"0\" state=\"17\"/>\n    <rngLane index=\"1\" state=\"5 123 456\"/>\n"
      "  </rngState>\n  <vehicle id=\"a\" state=\"99\"/>\n</snapshot>\n";
  const auto counts = internal::ReadRngCounts(xml);
  EXPECT_EQ(counts.at("default"), 26);
  EXPECT_EQ(counts.at("routeHandler"), 16);
  EXPECT_EQ(counts.at("rngLane[0]"), 17);
  EXPECT_EQ(counts.at("rngLane[1]"), 5);
  EXPECT_EQ(counts.count("state"), 0u);  // the vehicle's is no generator
  const std::string shifted =
      internal::SubtractRngCounts(xml, {{"default", 20}, {"rngLane[0]", 7}, {"rngLane[1]", 5}});
  const auto after = internal::ReadRngCounts(shifted);
  EXPECT_EQ(after.at("default"), 6);
  EXPECT_EQ(after.at("routeHandler"), 16);
  EXPECT_EQ(after.at("rngLane[0]"), 10);
  EXPECT_NE(shifted.find("state=\"5 123 456\""), std::string::npos);  // full states stay
  EXPECT_NE(shifted.find("<vehicle id=\"a\" state=\"99\"/>"), std::string::npos);
}

TEST(SumoStateFileTest, ReplayLogsRoundTrip) {
  internal::ReplayLog log;
  log.scenario_key = "0123456789abcdef";
  log.entries = {{'S', 12}, {'X', 0, 1.0 / 3.0, -2.5e-7, -3.1, 0.1}, {'E'}, {'S', 1}};
  const std::string text = "<snapshot/>\n" + internal::FormatReplayLog(log);
  EXPECT_EQ(text.find("--", text.find("<!--") + 4), text.rfind("-->"));  // one comment
  const auto back = internal::ParseReplayLog(text);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->scenario_key, log.scenario_key);
  ASSERT_EQ(back->entries.size(), 4u);
  EXPECT_EQ(back->entries[0].steps, 12);
  EXPECT_EQ(back->entries[1].kind, 'X');
  EXPECT_EQ(back->entries[1].x, 1.0 / 3.0);  // exact
  EXPECT_EQ(back->entries[1].y, -2.5e-7);
  EXPECT_EQ(back->entries[1].heading, -3.1);
  EXPECT_EQ(back->entries[2].kind, 'E');
  EXPECT_FALSE(internal::ParseReplayLog("<snapshot/>").has_value());
  EXPECT_THROW(internal::ParseReplayLog("<!-- gtrs-replay/1\nQ 1\n-->"), std::runtime_error);
}

// The polygon helpers on their own.

TEST(SumoMapGeometryTest, BuffersAStraightLaneIntoItsRectangle) {
  const auto p = internal::BufferCenterline({{0.0, 0.0}, {10.0, 0.0}}, 1.6);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->ring.size(), 4u);
  EXPECT_NEAR(std::abs(Area(p->ring)), 10.0 * 3.2, 1e-9);
  EXPECT_NEAR(p->box.min_y, -1.6, 1e-12);
  EXPECT_NEAR(p->box.max_y, 1.6, 1e-12);
}

TEST(SumoMapGeometryTest, MitresRightAngles) {
  const auto p = internal::BufferCenterline({{0.0, 0.0}, {10.0, 0.0}, {10.0, 10.0}}, 1.0);
  ASSERT_TRUE(p.has_value());
  EXPECT_TRUE(Simple(p->ring));
  // Outer corner at (11, -1), inner at (9, 1).
  bool outer = false, inner = false;
  for (const Vec2& v : p->ring) {
    outer = outer || (std::abs(v.x - 11.0) < 1e-9 && std::abs(v.y + 1.0) < 1e-9);
    inner = inner || (std::abs(v.x - 9.0) < 1e-9 && std::abs(v.y - 1.0) < 1e-9);
  }
  EXPECT_TRUE(outer);
  EXPECT_TRUE(inner);
  EXPECT_NEAR(std::abs(Area(p->ring)), 2.0 * 20.0, 1e-9);
}

TEST(SumoMapGeometryTest, TightTurnsStillGiveSimpleRings) {
  // A U-turn of radius 1 m buffered by 1.6 m: the inner offset loops back
  // on itself and must be cut.
  std::vector<Vec2> u;
  for (int i = 0; i <= 12; ++i) {
    const double a = -kPi / 2 + kPi * i / 12.0;
    u.push_back({5.0 + std::cos(a), 1.0 + std::sin(a)});
  }
  u.insert(u.begin(), Vec2{0.0, 0.0});
  u.push_back({0.0, 2.0});
  const auto p = internal::BufferCenterline(u, 1.6);
  ASSERT_TRUE(p.has_value());
  EXPECT_TRUE(Simple(p->ring));
  EXPECT_TRUE(core::PolygonContainsStrict(*p, {2.5, 0.0}));
  EXPECT_TRUE(core::PolygonContainsStrict(*p, {6.0, 1.0}));
  // A zig-zag sharper than 120 degrees.
  const auto z = internal::BufferCenterline({{0, 0}, {10, 0}, {0, 1}, {10, 2}}, 1.0);
  ASSERT_TRUE(z.has_value());
  EXPECT_TRUE(Simple(z->ring));
  EXPECT_NE(Area(z->ring), 0.0);
}

TEST(SumoMapGeometryTest, ConvexHullDropsInteriorAndCollinearPoints) {
  const auto hull = internal::ConvexHull({{0, 0}, {2, 0}, {1, 0}, {2, 2}, {0, 2}, {1, 1}, {0, 1}});
  EXPECT_EQ(hull.size(), 4u);
  EXPECT_NEAR(Area(hull), 4.0, 1e-12);  // counter-clockwise
}

TEST(SumoMapGeometryTest, RemovesLoopsFromPolylines) {
  // A line that crosses itself once: the loop between the crossing goes.
  const auto line = internal::RemoveLoops({{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, -2}, {6, -2}});
  ASSERT_EQ(line.size(), 4u);
  EXPECT_NEAR(line[1].x, 2.0, 1e-12);
  EXPECT_NEAR(line[1].y, 0.0, 1e-12);
  EXPECT_NEAR(line[2].y, -2.0, 1e-12);
}

}  // namespace
}  // namespace gtrs::sim

namespace gtrs::sim {
namespace {

// Cached handover states (sim/sumo/state_cache.h).
class SumoStateCacheTest : public testing::TempDirTest {
 protected:
  SumoOptions Cached() const {
    SumoOptions o;
    o.start = SumoOptions::Start::kFromState;
    o.cache_dir = Temp("cache");
    return o;
  }
  static SumoOptions Uncached() {
    SumoOptions o;
    o.start = SumoOptions::Start::kFromState;
    return o;
  }
  // The world's snapshots at its start and after each of `steps` steps.
  static std::vector<Snapshot> Drive(const scenarios::Scenario& s, const SumoOptions& o,
                                     int steps) {
    auto world = OpenSumoWorld(s, o);
    std::vector<Snapshot> out = {world->Observe()};
    for (int k = 0; k < steps; ++k) {
      world->Step();
      out.push_back(world->Observe());
    }
    return out;
  }
  static void ExpectSameDrive(const std::vector<Snapshot>& a, const std::vector<Snapshot>& b,
                              const std::string& what) {
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k)
      ExpectSameSnapshot(a[k], b[k], 0.0, what + ", step " + std::to_string(k));
  }
};

// The shipped crossings network, whose demand has person flows.
scenarios::Scenario PedestrianScenario() {
  const std::string net = std::string(GTRS_SOURCE_DIR) + "/scenarios/networks/";
  scenarios::Scenario s;
  s.name = "crossings-right";
  s.net_file = net + "crossings/crossings.net.xml";
  s.route_files = {net + "crossings/cars.rou.xml", net + "crossings/persons.rou.xml"};
  s.additional_files = {net + "vtypes.add.xml"};
  s.seed = 1;
  s.ego.route = {"A1B1", "B1B0", "B0bottom1"};
  s.ego.depart_s = 60.0;
  s.ego.depart_lane = 1;
  s.ego.depart_pos_m = 30.0;
  s.ego.depart_speed_mps = 8.0;
  s.t0_s = 62.0;
  return s;
}

TEST_F(SumoStateCacheTest, CachedComputedAndUncachedWorldsDriveTheSame) {
  const scenarios::Scenario s = EastScenario();
  EXPECT_EQ(CheckCachedState(s, Temp("cache")).state, CachedStateCheck::State::kMissing);
  const std::vector<Snapshot> computed = Drive(s, Cached(), 30);  // fills the entry
  const CachedStateCheck check = CheckCachedState(s, Temp("cache"));
  EXPECT_EQ(check.state, CachedStateCheck::State::kValid) << check.reason;
  EXPECT_TRUE(std::filesystem::is_regular_file(check.path)) << check.path;
  ExpectSameDrive(computed, Drive(s, Cached(), 30), "from the cache");
  ExpectSameDrive(computed, Drive(s, Uncached(), 30), "without a cache");
  // The world starts where SUMO's own driver brought it (persons within
  // SUMO's 6 significant digits).
  ExpectSameSnapshot(Drive(s, {}, 0)[0], computed[0], 1e-4, "at the handover");
  EXPECT_NE(FindObject(computed.back(), "late_car"), nullptr);  // demand after t0 still comes
}

TEST_F(SumoStateCacheTest, PersonFlowsComeBackOnceFromTheState) {
  // SUMO 1.15 crashes parsing a person flow whose persons a loaded state
  // holds; the backend leaves such flows out of the demand it loads.
  const scenarios::Scenario s = PedestrianScenario();
  const std::vector<Snapshot> computed = Drive(s, Cached(), 30);
  const auto persons = [](const Snapshot& snap) {
    int n = 0;
    for (const ObjectSnapshot& o : snap.objects) n += o.type == core::ObjectType::kPedestrian;
    return n;
  };
  const Snapshot direct = Drive(s, {}, 0)[0];
  EXPECT_GT(persons(direct), 0);
  EXPECT_EQ(persons(computed[0]), persons(direct));
  ExpectSameDrive(computed, Drive(s, Cached(), 30), "from the cache");
}

TEST_F(SumoStateCacheTest, StaleAndDamagedEntriesAreRebuiltNeverUsed) {
  const scenarios::Scenario s = EastScenario();
  const std::vector<Snapshot> computed = Drive(s, Cached(), 10);
  const std::string path = CheckCachedState(s, Temp("cache")).path;
  const std::string good = ReadAll(path);
  const auto rewrite = [&](const std::string& text) { std::ofstream(path) << text; };
  const auto expect = [&](CachedStateCheck::State state, const std::string& reason,
                          const std::string& what) {
    const CachedStateCheck c = CheckCachedState(s, Temp("cache"));
    EXPECT_EQ(c.state, state) << what;
    EXPECT_NE(c.reason.find(reason), std::string::npos) << what << ": " << c.reason;
    // Opening the world rebuilds it: the same drive and a valid entry again.
    ExpectSameDrive(computed, Drive(s, Cached(), 10), what);
    EXPECT_EQ(ReadAll(path), good) << what;
  };
  // Another SUMO version or backend revision: stale.
  std::string other = good;
  other.replace(other.find("sumo SUMO "), 10, "sumo SUMO 0.");
  rewrite(other);
  expect(CachedStateCheck::State::kStale, "made by SUMO 0.", "another SUMO");
  other = good;
  other.replace(other.find("backend ") + 8, 4, "0000");
  rewrite(other);
  expect(CachedStateCheck::State::kStale, "revision of the SUMO backend", "another backend");
  // Cut short, altered, or without its trailer: damaged.
  rewrite(good.substr(0, good.size() / 2));
  expect(CachedStateCheck::State::kDamaged, "no gtrs-handover-state trailer", "cut in half");
  other = good;
  other[other.find("<vehicle ") + 1] = 'V';
  rewrite(other);
  expect(CachedStateCheck::State::kDamaged, "SHA-256", "one byte changed");
  rewrite(good.substr(0, good.size() - 8));
  expect(CachedStateCheck::State::kDamaged, "cut short", "trailer cut");
  // A scenario whose inputs differ does not take the entry.
  scenarios::Scenario reseeded = s;
  reseeded.seed = 8;
  EXPECT_EQ(CheckCachedState(reseeded, Temp("cache")).state, CachedStateCheck::State::kStale);
}

TEST_F(SumoStateCacheTest, SavedStatesOfAWorldFromTheCacheReplayFromItsHandover) {
  const scenarios::Scenario s = EastScenario();
  Drive(s, Cached(), 0);
  auto world = OpenSumoWorld(s, Cached());
  for (int k = 0; k < 5; ++k) world->Step();
  world->SetEgoExternal(world->Observe().ego.rear_axle, 4.0);
  world->Step();
  const std::string path = Temp("state.xml");
  world->SaveState(path);
  std::vector<Snapshot> first;
  for (int k = 0; k < 15; ++k) {
    world->Step();
    first.push_back(world->Observe());
  }
  world->LoadState(path);
  for (int k = 0; k < 15; ++k) {
    world->Step();
    ExpectSameSnapshot(first[k], world->Observe(), 0.0, "step " + std::to_string(k));
  }
  // Its replay log belongs to that handover state: a direct world refuses it.
  world.reset();
  auto direct = OpenSumoWorld(s);
  EXPECT_THROW(direct->LoadState(path), SimulatorError);
}

TEST(SumoStateFileTest, LeavesOutThePersonFlowsAStateHolds) {
  const std::string routes =
      "<routes>\n"
      "  <!-- <personFlow id=\"commented\"/> -->\n"
      "  <personFlow id=\"held\" begin=\"0\" period=\"10\"><walk from=\"a\" to=\"b\"/>"
      "</personFlow>\n"
      "  <vehicle id=\"car\" depart=\"0\"/>\n"
      "  <personFlow id='later' begin=\"500\"><walk from=\"a\" to=\"b\"/></personFlow>\n"
      "  <containerFlow id=\"boxes\" begin=\"0\"/>\n"
      "</routes>\n";
  const std::string state =
      "<snapshot><person id=\"held.0\"/><container id=\"boxes.0\"/><person id=\"commented.0\"/>"
      "</snapshot>";
  const std::optional<std::string> kept = internal::WithoutFlowsInState(routes, state);
  ASSERT_TRUE(kept.has_value());
  EXPECT_EQ(*kept,
            "<routes>\n"
            "  <!-- <personFlow id=\"commented\"/> -->\n"
            "  \n"
            "  <vehicle id=\"car\" depart=\"0\"/>\n"
            "  <personFlow id='later' begin=\"500\"><walk from=\"a\" to=\"b\"/></personFlow>\n"
            "  \n"
            "</routes>\n");
  EXPECT_FALSE(internal::WithoutFlowsInState(routes, "<snapshot/>").has_value());
}

}  // namespace
}  // namespace gtrs::sim
