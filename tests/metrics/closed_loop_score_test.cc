#include "metrics/closed_loop_score.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.h"

namespace gtrs::metrics {
namespace {

using core::ObjectType;
using core::Pose2;
using core::Vec2;

constexpr double kDt = 0.1;

core::Polygon Rect(double x0, double y0, double x1, double y1) {
  return core::Polygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
}

// Two parallel 3.5 m lanes along +x (l0 at y = 0, l1 at y = 3.5), one
// roadblock around both; speed limit as given.
core::Map TwoLaneRoad(double speed_limit_mps) {
  core::Map map;
  for (int i = 0; i < 2; ++i) {
    core::Lane lane;
    lane.id = "l" + std::to_string(i);
    lane.roadblock = "r0";
    const double y = 3.5 * i;
    lane.polygon = Rect(-100.0, y - 1.75, 400.0, y + 1.75);
    lane.centerline = {{-100.0, y}, {400.0, y}};
    lane.speed_limit_mps = speed_limit_mps;
    map.lanes.push_back(lane);
  }
  core::Roadblock block;
  block.id = "r0";
  block.polygon = Rect(-100.0, -1.75, 400.0, 5.25);
  map.roadblocks.push_back(block);
  return map;
}

// A drive from x = 0 along `heading`, speed per step from `speed_at`
// (positions integrated), acceleration from the speed's differences.
template <typename SpeedAt>
std::vector<ClsEgoState> Drive(int steps, double y, double heading, SpeedAt speed_at) {
  std::vector<ClsEgoState> ego(steps);
  double s = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double v = speed_at(k);
    if (k > 0) s += 0.5 * (speed_at(k - 1) + v) * kDt;
    ego[k].t_s = k * kDt;
    ego[k].rear_axle = {s * std::cos(heading), y + s * std::sin(heading), heading};
    ego[k].vx_mps = v;
    ego[k].ax_mps2 = k + 1 < steps ? (speed_at(k + 1) - v) / kDt : (v - speed_at(k - 1)) / kDt;
  }
  return ego;
}

std::vector<ClsEgoState> ConstantDrive(int steps, double speed, double y = 0.0,
                                       double heading = 0.0) {
  return Drive(steps, y, heading, [speed](int) { return speed; });
}

std::vector<Pose2> PosesOf(const std::vector<ClsEgoState>& ego) {
  std::vector<Pose2> poses;
  for (const ClsEgoState& e : ego) poses.push_back(e.rear_axle);
  return poses;
}

// The ego drive on the two-lane road, the expert driving the same, no one else.
ClsInput Input(std::vector<ClsEgoState> ego, double speed_limit_mps = 10.0) {
  ClsInput in;
  in.expert = PosesOf(ego);
  in.objects.assign(ego.size(), {});
  in.ego = std::move(ego);
  in.map = TwoLaneRoad(speed_limit_mps);
  in.route_roadblocks = {"r0"};
  return in;
}

ClsObject Object(const std::string& id, ObjectType type, double x, double y, double heading,
                 double speed, double length = 4.5, double width = 2.0) {
  ClsObject o;
  o.id = id;
  o.type = type;
  o.length_m = length;
  o.width_m = width;
  o.center = {x, y, heading};
  o.vx_mps = speed * std::cos(heading);
  o.vy_mps = speed * std::sin(heading);
  return o;
}

// An object at every step, moving at constant velocity from (x, y).
void AddMovingObject(ClsInput* in, const ClsObject& at_t0) {
  for (size_t k = 0; k < in->ego.size(); ++k) {
    ClsObject o = at_t0;
    o.center.x += o.vx_mps * kDt * k;
    o.center.y += o.vy_mps * kDt * k;
    in->objects[k].push_back(o);
  }
}

void ExpectAllOne(const ClsScores& s) {
  EXPECT_EQ(s.no_at_fault_collisions, 1.0);
  EXPECT_EQ(s.drivable_area_compliance, 1.0);
  EXPECT_EQ(s.driving_direction_compliance, 1.0);
  EXPECT_EQ(s.making_progress, 1.0);
  EXPECT_EQ(s.ttc_within_bound, 1.0);
  EXPECT_EQ(s.speed_limit_compliance, 1.0);
  EXPECT_DOUBLE_EQ(s.progress_along_expert_route, 1.0);
  EXPECT_EQ(s.comfortable, 1.0);
  EXPECT_DOUBLE_EQ(s.score, 1.0);
}

TEST(ClosedLoopScoreTest, CleanDriveAtTheLimitScoresOne) {
  const ClsScores s = ClosedLoopScore(Input(ConstantDrive(151, 10.0)));
  ExpectAllOne(s);
  EXPECT_NEAR(s.ego_progress_m, 150.0, 1e-9);
  EXPECT_NEAR(s.expert_progress_m, 150.0, 1e-9);
  EXPECT_EQ(s.first_at_fault_step, -1);
  EXPECT_EQ(s.min_ttc_s, std::numeric_limits<double>::infinity());
}

TEST(ClosedLoopScoreTest, RearEndingAStoppedCarIsAtFaultAndZeroesTheScore) {
  ClsInput in = Input(ConstantDrive(81, 10.0));
  AddMovingObject(&in, Object("parked", ObjectType::kVehicle, 60.0, 0.0, 0.0, 0.0));
  const ClsScores s = ClosedLoopScore(in);
  EXPECT_EQ(s.no_at_fault_collisions, 0.0);
  EXPECT_EQ(s.at_fault_collisions_vehicle, 1);
  // Front bumper (rear axle + 4.049 m) reaches the car's rear (57.75 m) after 5.37 s.
  EXPECT_EQ(s.first_at_fault_step, 54);
  EXPECT_EQ(s.ttc_within_bound, 0.0);
  EXPECT_EQ(s.score, 0.0);
}

TEST(ClosedLoopScoreTest, BeingRearEndedWhileStoppedDoesNotCount) {
  ClsInput in = Input(ConstantDrive(61, 0.0));
  // Catches the stopped ego after about 5.3 s.
  AddMovingObject(&in, Object("follower", ObjectType::kVehicle, -30.0, 0.0, 0.0, 5.0));
  const ClsScores s = ClosedLoopScore(in);
  EXPECT_EQ(s.collisions, 1);
  ExpectAllOne(s);  // the expert stood still too
  EXPECT_EQ(s.first_at_fault_step, -1);
}

TEST(ClosedLoopScoreTest, BeingRearEndedWhileDrivingDoesNotCount) {
  ClsInput in = Input(ConstantDrive(61, 3.0));
  AddMovingObject(&in, Object("follower", ObjectType::kVehicle, -20.0, 0.0, 0.0, 8.0));
  const ClsScores s = ClosedLoopScore(in);
  EXPECT_EQ(s.collisions, 1);
  EXPECT_EQ(s.no_at_fault_collisions, 1.0);
  EXPECT_EQ(s.ttc_within_bound, 1.0);  // the follower is behind: not a TTC track
  EXPECT_DOUBLE_EQ(s.score, 1.0);
}

TEST(ClosedLoopScoreTest, HittingOneStaticObjectHalvesAndTwoZero) {
  ClsInput one = Input(ConstantDrive(81, 10.0));
  AddMovingObject(&one, Object("cone1", ObjectType::kStatic, 30.0, 0.0, 0.0, 0.0, 0.5, 0.5));
  const ClsScores s1 = ClosedLoopScore(one);
  EXPECT_EQ(s1.at_fault_collisions_object, 1);
  EXPECT_DOUBLE_EQ(s1.no_at_fault_collisions, 0.5);  // nuPlan tolerates one object: 1 - 1/2
  EXPECT_EQ(s1.ttc_within_bound, 0.0);               // TTC is 0 at an at-fault step
  // 0.5 x (5 EP + 5 x 0 + 4 SLC + 2 C) / 16
  EXPECT_DOUBLE_EQ(s1.score, 0.5 * 11.0 / 16.0);

  ClsInput two = one;
  AddMovingObject(&two, Object("cone2", ObjectType::kStatic, 50.0, 0.0, 0.0, 0.0, 0.5, 0.5));
  const ClsScores s2 = ClosedLoopScore(two);
  EXPECT_EQ(s2.at_fault_collisions_object, 2);
  EXPECT_EQ(s2.no_at_fault_collisions, 0.0);
  EXPECT_EQ(s2.score, 0.0);
}

TEST(ClosedLoopScoreTest, HittingAPedestrianZeroes) {
  ClsInput in = Input(ConstantDrive(81, 10.0));
  AddMovingObject(&in, Object("ped", ObjectType::kPedestrian, 40.0, 0.0, 0.0, 0.0, 0.6, 0.6));
  const ClsScores s = ClosedLoopScore(in);
  EXPECT_EQ(s.at_fault_collisions_vru, 1);
  EXPECT_EQ(s.no_at_fault_collisions, 0.0);
}

// A car in the left lane turning 0.1 rad into the ego's side.
ClsInput SideSwipe(double ego_y) {
  ClsInput in = Input(ConstantDrive(41, 10.0, ego_y));
  AddMovingObject(&in, Object("merger", ObjectType::kVehicle, 1.461, ego_y + 3.5, -0.1, 10.0));
  return in;
}

TEST(ClosedLoopScoreTest, LateralCollisionCountsOnlyBetweenLanes) {
  const ClsScores in_lane = ClosedLoopScore(SideSwipe(0.0));
  EXPECT_EQ(in_lane.collisions, 1);
  EXPECT_EQ(in_lane.no_at_fault_collisions, 1.0);
  EXPECT_EQ(in_lane.first_at_fault_step, -1);

  // Straddling the lane line: nuPlan blames the ego for lateral contact.
  const ClsScores straddling = ClosedLoopScore(SideSwipe(1.75));
  EXPECT_EQ(straddling.collisions, 1);
  EXPECT_EQ(straddling.no_at_fault_collisions, 0.0);
  EXPECT_EQ(straddling.at_fault_collisions_vehicle, 1);
}

TEST(ClosedLoopScoreTest, LeavingTheDrivableAreaBeyondThirtyCentimetresZeroesDac) {
  const double half_width = core::VehicleParams{}.half_width();
  // Rear-axle y putting the right-hand corners `out` metres past the road edge.
  const auto outside_by = [&](double out) { return -1.75 - out + half_width; };
  const ClsScores far = ClosedLoopScore(Input(ConstantDrive(101, 10.0, outside_by(0.5))));
  EXPECT_EQ(far.drivable_area_compliance, 0.0);
  EXPECT_EQ(far.score, 0.0);

  const ClsScores near = ClosedLoopScore(Input(ConstantDrive(101, 10.0, outside_by(0.2))));
  EXPECT_EQ(near.drivable_area_compliance, 1.0);
}

TEST(ClosedLoopScoreTest, DrivingAgainstTheLaneGivesHalfThenZero) {
  // Backward travel along the baseline over DDC's window (11 steps, 1.1 s).
  const ClsScores slow = ClosedLoopScore(Input(ConstantDrive(101, 1.0, 0.0, std::numbers::pi)));
  EXPECT_NEAR(slow.max_wrong_way_m, 1.1, 1e-9);
  EXPECT_EQ(slow.driving_direction_compliance, 1.0);

  const ClsScores medium = ClosedLoopScore(Input(ConstantDrive(101, 3.0, 0.0, std::numbers::pi)));
  EXPECT_NEAR(medium.max_wrong_way_m, 3.3, 1e-9);
  EXPECT_EQ(medium.driving_direction_compliance, 0.5);
  EXPECT_DOUBLE_EQ(medium.score, 0.5);

  const ClsScores fast = ClosedLoopScore(Input(ConstantDrive(101, 10.0, 0.0, std::numbers::pi)));
  EXPECT_NEAR(fast.max_wrong_way_m, 11.0, 1e-9);
  EXPECT_EQ(fast.driving_direction_compliance, 0.0);
}

TEST(ClosedLoopScoreTest, StandingStillWhileTheExpertDrivesMakesNoProgress) {
  ClsInput in = Input(ConstantDrive(151, 0.0));
  in.expert = PosesOf(ConstantDrive(151, 10.0));
  const ClsScores s = ClosedLoopScore(in);
  EXPECT_NEAR(s.progress_along_expert_route, 2.0 / 150.0, 1e-9);  // max(0, 2 m) / 150 m
  EXPECT_EQ(s.making_progress, 0.0);
  EXPECT_EQ(s.score, 0.0);
}

TEST(ClosedLoopScoreTest, HalfTheExpertsProgressScoresHalf) {
  ClsInput in = Input(ConstantDrive(151, 5.0));
  in.expert = PosesOf(ConstantDrive(151, 10.0));
  const ClsScores s = ClosedLoopScore(in);
  EXPECT_NEAR(s.ego_progress_m, 75.0, 1e-9);
  EXPECT_NEAR(s.progress_along_expert_route, 0.5, 1e-9);
  EXPECT_EQ(s.making_progress, 1.0);
  // Hand-computed with nuPlan's weights: (5 x 0.5 + 5 + 4 + 2) / 16.
  EXPECT_NEAR(s.score, 13.5 / 16.0, 1e-9);
}

TEST(ClosedLoopScoreTest, SpeedingLowersSpeedLimitComplianceByOverspeedTime) {
  // 1 m/s over the 10 m/s limit at all 151 steps of a 15 s drive:
  // 1 - sum(overspeed) dt / (2.23 m/s x 15 s).
  const ClsScores s = ClosedLoopScore(Input(ConstantDrive(151, 11.0), 10.0));
  const double slc = 1.0 - 151 * 1.0 * 0.1 / (2.23 * 15.0);
  EXPECT_NEAR(s.speed_limit_compliance, slc, 1e-9);
  EXPECT_NEAR(s.score, (5.0 + 5.0 + 4.0 * slc + 2.0) / 16.0, 1e-9);

  const ClsScores way_over = ClosedLoopScore(Input(ConstantDrive(151, 13.0), 10.0));
  EXPECT_EQ(way_over.speed_limit_compliance, 0.0);

  ClsInput unknown = Input(ConstantDrive(151, 13.0), 10.0);
  for (core::Lane& lane : unknown.map.lanes) lane.speed_limit_mps.reset();
  EXPECT_EQ(ClosedLoopScore(unknown).speed_limit_compliance, 1.0);
}

// Lane a (x < 0) -> connector c (0 ... 20 m, in a junction) -> lane b.
ClsInput ThroughJunction(double speed_mps) {
  ClsInput in = Input(ConstantDrive(101, speed_mps));
  core::Map& map = in.map;
  map = {};
  const auto lane = [&](const std::string& id, double x0, double x1, bool connector, double limit,
                        std::vector<std::string> successors) {
    core::Lane l;
    l.id = id;
    l.roadblock = "rb_" + id;
    l.connector = connector;
    l.polygon = Rect(x0, -1.75, x1, 1.75);
    l.centerline = {{x0, 0.0}, {x1, 0.0}};
    l.speed_limit_mps = limit;
    l.successors = std::move(successors);
    map.lanes.push_back(l);
    map.roadblocks.push_back({l.roadblock, connector, l.polygon});
  };
  lane("a", -100.0, 0.0, false, 10.0, {"c"});
  lane("c", 0.0, 20.0, true, 5.0, {"b"});
  lane("b", 20.0, 400.0, false, 10.0, {});
  map.intersections.push_back({"j", Rect(0.0, -1.75, 20.0, 1.75)});
  return in;
}

TEST(ClosedLoopScoreTest, ConnectorsTakeTheirNeighbourLanesLimit) {
  // nuPlan ignores a connector's own limit (5 m/s here) for the lanes' 10 m/s.
  const ClsScores at_limit = ClosedLoopScore(ThroughJunction(10.0));
  ExpectAllOne(at_limit);

  const ClsScores over = ClosedLoopScore(ThroughJunction(11.0));
  EXPECT_NEAR(over.speed_limit_compliance, 1.0 - 101 * 1.0 * 0.1 / (2.23 * 10.0), 1e-9);
}

TEST(ClosedLoopScoreTest, HarshBrakingIsUncomfortableGentleIsNot) {
  // 15 m/s, braking from t = 2 s to 4 s: at 6 m/s^2 (past nuPlan's -4.05).
  const auto harsh = [](int k) { return k < 20 ? 15.0 : k < 40 ? 15.0 - 0.6 * (k - 20) : 3.0; };
  const ClsScores s = ClosedLoopScore(Input(Drive(81, 0.0, 0.0, harsh), 15.0));
  EXPECT_EQ(s.comfortable, 0.0);
  EXPECT_NEAR(s.score, 14.0 / 16.0, 1e-9);

  // Deceleration ramped to 2 m/s^2 over 1 s (jerk 2 m/s^3), held, ramped off.
  const auto gentle = [](int k) {
    const double t = k * kDt;
    if (t <= 2.0) return 15.0;
    if (t <= 3.0) return 15.0 - (t - 2.0) * (t - 2.0);                    // a = -2 (t - 2)
    if (t <= 5.0) return 14.0 - 2.0 * (t - 3.0);                          // a = -2
    if (t <= 6.0) return 10.0 - 2.0 * (t - 5.0) + (t - 5.0) * (t - 5.0);  // back to 0
    return 9.0;
  };
  EXPECT_EQ(ClosedLoopScore(Input(Drive(81, 0.0, 0.0, gentle), 15.0)).comfortable, 1.0);
}

TEST(ClosedLoopScoreTest, FastYawIsUncomfortable) {
  // 2 m/s on a 1.2 rad/s turn (nuPlan's yaw-rate bound is 0.95 rad/s).
  ClsInput in = Input(ConstantDrive(41, 2.0));
  for (int k = 0; k < 41; ++k) {
    const double h = 1.2 * k * kDt;
    const double r = 2.0 / 1.2;
    in.ego[k].rear_axle = {r * std::sin(h), r * (1.0 - std::cos(h)), h};
    in.ego[k].ax_mps2 = 0.0;
    in.ego[k].ay_mps2 = 2.0 * 1.2;
    in.ego[k].yaw_rate_radps = 1.2;
  }
  in.expert = PosesOf(in.ego);
  EXPECT_EQ(ClosedLoopScore(in).comfortable, 0.0);
}

TEST(ClosedLoopScoreTest, ClosingOnASlowerCarBreaksTheTtcBound) {
  // 10.25 m bumper to bumper, closing at 5 m/s for 1.5 s (2.75 m left).
  const double lead_x = 4.049 + 10.25 + 2.25;
  ClsInput closing = Input(ConstantDrive(16, 10.0), 15.0);
  AddMovingObject(&closing, Object("lead", ObjectType::kVehicle, lead_x, 0.0, 0.0, 5.0));
  const ClsScores s = ClosedLoopScore(closing);
  EXPECT_EQ(s.no_at_fault_collisions, 1.0);
  EXPECT_NEAR(s.min_ttc_s, 0.6, 1e-9);  // 2.75 m at 5 m/s, first 0.1 s step past 0.55 s
  EXPECT_EQ(s.ttc_within_bound, 0.0);
  EXPECT_NEAR(s.score, 11.0 / 16.0, 1e-9);

  // The same gap held at the same speed: no projected collision.
  ClsInput following = Input(ConstantDrive(16, 10.0), 15.0);
  AddMovingObject(&following, Object("lead", ObjectType::kVehicle, lead_x, 0.0, 0.0, 10.0));
  const ClsScores f = ClosedLoopScore(following);
  EXPECT_EQ(f.ttc_within_bound, 1.0);
  EXPECT_EQ(f.min_ttc_s, std::numeric_limits<double>::infinity());
}

TEST(ClosedLoopScoreTest, CombineUsesNuplansWeights) {
  ClsScores s;
  s.no_at_fault_collisions = 0.5;
  s.progress_along_expert_route = 0.8;
  s.ttc_within_bound = 0.0;
  s.speed_limit_compliance = 0.6;
  s.comfortable = 1.0;
  // 0.5 x (5 x 0.8 + 5 x 0 + 4 x 0.6 + 2 x 1) / (5 + 5 + 4 + 2)
  EXPECT_DOUBLE_EQ(CombineCls(s), 0.5 * 8.4 / 16.0);
  ClsConfig zero;
  zero.weight_progress = zero.weight_ttc = zero.weight_speed_limit = zero.weight_comfort = 0.0;
  EXPECT_EQ(CombineCls(s, zero), 0.0);
}

TEST(ClosedLoopScoreTest, BusyDriveIsDeterministic) {
  ClsInput in = Input(ConstantDrive(151, 10.0), 15.0);
  for (int i = 0; i < 50; ++i) {
    const double lane_y = 3.5 * (i % 2);
    AddMovingObject(&in, Object("car" + std::to_string(i), ObjectType::kVehicle, -60.0 + 9.0 * i,
                                lane_y, 0.0, 4.0 + 0.2 * i));
  }
  const ClsScores a = ClosedLoopScore(in);
  const ClsScores b = ClosedLoopScore(in);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.min_ttc_s, b.min_ttc_s);
  EXPECT_EQ(a.first_at_fault_step, b.first_at_fault_step);
  EXPECT_GE(a.score, 0.0);
  EXPECT_LE(a.score, 1.0);
}

// Runs f and returns the InputError it throws.
template <typename F>
core::InputError Refusal(F f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return core::InputError("", "");
}

TEST(ClosedLoopScoreTest, BadInputIsRefusedNamingTheField) {
  const ClsInput good = Input(ConstantDrive(21, 10.0));

  ClsInput empty = good;
  empty.ego.clear();
  empty.objects.clear();
  core::InputError e = Refusal([&] { ClosedLoopScore(empty); });
  EXPECT_EQ(e.where(), "cls input");
  EXPECT_NE(e.problem().find("ego"), std::string::npos) << e.what();

  ClsInput mismatch = good;
  mismatch.objects.pop_back();
  e = Refusal([&] { ClosedLoopScore(mismatch); });
  EXPECT_NE(e.problem().find("objects"), std::string::npos) << e.what();

  ClsInput nan = good;
  nan.ego[3].vx_mps = std::nan("");
  e = Refusal([&] { ClosedLoopScore(nan); });
  EXPECT_NE(e.problem().find("ego[3].vx_mps"), std::string::npos) << e.what();

  ClsInput object_nan = good;
  object_nan.objects[2].push_back(
      Object("x", ObjectType::kVehicle, std::numeric_limits<double>::infinity(), 0, 0, 0));
  e = Refusal([&] { ClosedLoopScore(object_nan); });
  EXPECT_NE(e.problem().find("objects[2][0].center.x"), std::string::npos) << e.what();

  ClsInput gap = good;
  for (size_t k = 2; k < gap.ego.size(); ++k) gap.ego[k].t_s += 0.1;
  e = Refusal([&] { ClosedLoopScore(gap); });
  EXPECT_NE(e.problem().find("ego[2].t_s"), std::string::npos) << e.what();

  ClsInput no_expert = good;
  no_expert.expert.clear();
  e = Refusal([&] { ClosedLoopScore(no_expert); });
  EXPECT_NE(e.problem().find("expert"), std::string::npos) << e.what();

  ClsConfig bad;
  bad.weight_ttc = -1.0;
  bad.ttc_time_step_s = 0.0;
  e = Refusal([&] { ClosedLoopScore(good, bad); });
  EXPECT_EQ(e.where(), "cls config");
  EXPECT_NE(e.problem().find("weight_"), std::string::npos) << e.what();
  EXPECT_NE(e.problem().find("ttc_time_step_s"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace gtrs::metrics
