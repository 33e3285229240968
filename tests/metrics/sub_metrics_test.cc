// Hand-built scenes where the right answer of each sub-metric is known, each
// checked both ways.

#include "metrics/sub_metrics.h"

#include <gtest/gtest.h>

#include "metrics/epdms.h"
#include "tests/support/scene_builder.h"

namespace gtrs::metrics {
namespace {

using core::LightState;
using core::ObjectType;
using testing::LaneChangeTrajectory;
using testing::SceneBuilder;
using testing::StraightTrajectory;

RawScores Score(const core::Scene& scene, const core::Trajectory& t, bool with_history = true) {
  TrajectoryScorer scorer(scene, EpdmsConfig{});
  TrackedStates s;
  scorer.Track(t, &s);
  return scorer.Evaluate(s, with_history);
}

// --- NC ---

TEST(NoAtFaultCollision, StoppedLeadCarHitFromBehindIsAtFault) {
  SceneBuilder b(10.0);
  b.AddObject("lead", ObjectType::kVehicle, 25.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0)).nc, 0.0);
  // Braking to a stop before it avoids the hit.
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0, -5.0)).nc, 1.0);
}

TEST(NoAtFaultCollision, StaticObjectGivesHalf) {
  SceneBuilder b(10.0);
  b.AddObject("cone", ObjectType::kStatic, 25.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.5);
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0)).nc, 0.5);
  SceneBuilder other(10.0);
  other.AddObject("cone", ObjectType::kStatic, 25.0, 3.5, 0.0, 0.0, 0.0, 0.5, 0.5);
  EXPECT_EQ(Score(other.scene, StraightTrajectory(10.0)).nc, 1.0);
}

TEST(NoAtFaultCollision, RearEndedWhileStoppedIsNotAtFault) {
  SceneBuilder b(0.0);
  b.scene.pdm_closed = StraightTrajectory(0.0);
  b.AddObject("follower", ObjectType::kVehicle, -12.0, 0.0, 0.0, 8.0);
  const RawScores stopped = Score(b.scene, StraightTrajectory(0.0));
  EXPECT_EQ(stopped.nc, 1.0);
  // Driving into a slower car ahead is a front hit, at fault.
  SceneBuilder ahead(10.0);
  ahead.AddObject("slow", ObjectType::kVehicle, 15.0, 0.0, 0.0, 2.0);
  EXPECT_EQ(Score(ahead.scene, StraightTrajectory(10.0)).nc, 0.0);
}

TEST(NoAtFaultCollision, LateralHitCountsOnlyAcrossLanes) {
  // A car alongside moves sideways into our left flank while we stay in lane.
  SceneBuilder b(10.0);
  b.AddObject("side", ObjectType::kVehicle, 1.461, 3.5, -1.5707963, 10.0, -1.0);
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0)).nc, 1.0);
  // The same hit while straddling two lanes is at fault.
  SceneBuilder straddling(10.0);
  straddling.scene.ego.pose.y = 1.75;
  straddling.scene.route.centerline.clear();
  for (int x = -100; x <= 300; x += 2)
    straddling.scene.route.centerline.push_back({double(x), 1.75, 0.0});
  straddling.AddObject("side", ObjectType::kVehicle, 1.461, 5.25, -1.5707963, 10.0, -1.0);
  EXPECT_EQ(Score(straddling.scene, StraightTrajectory(10.0)).nc, 0.0);
}

TEST(NoAtFaultCollision, ObjectOverlappingEgoAtStartIsDropped) {
  SceneBuilder b(10.0);
  b.AddObject("ghost", ObjectType::kVehicle, 1.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0)).nc, 1.0);
}

TEST(NoAtFaultCollision, PedestrianCrossingAheadIsAtFault) {
  SceneBuilder b(10.0);
  b.AddObject("ped", ObjectType::kPedestrian, 20.0, -3.0, 1.57, 0.0, 1.5, 0.6, 0.6);
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0)).nc, 0.0);
}

// --- DAC ---

TEST(DrivableAreaCompliance, DriftOffTheRoadFails) {
  SceneBuilder b(10.0);
  EXPECT_EQ(Score(b.scene, LaneChangeTrajectory(10.0, -5.0, 2.5)).dac, 0.0);
  EXPECT_EQ(Score(b.scene, LaneChangeTrajectory(10.0, 3.5, 2.5)).dac, 1.0);
}

TEST(DrivableAreaCompliance, ConnectorPolygonsAreNotDrivable) {
  SceneBuilder b(10.0);
  b.WithJunction(30.0, 50.0);
  b.scene.map.intersections.clear();  // only the connector covers the gap now
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0)).dac, 0.0);
  SceneBuilder with(10.0);
  with.WithJunction(30.0, 50.0);
  EXPECT_EQ(Score(with.scene, StraightTrajectory(10.0)).dac, 1.0);
}

// --- DDC ---

TEST(DrivingDirectionCompliance, DriftIntoOncomingLane) {
  SceneBuilder b(10.0);
  EXPECT_EQ(Score(b.scene, LaneChangeTrajectory(10.0, 7.0, 1.5)).ddc, 0.0);
  EXPECT_EQ(Score(b.scene, LaneChangeTrajectory(10.0, 3.5, 1.5)).ddc, 1.0);
}

TEST(DrivingDirectionCompliance, HalfForShortOncomingDistance) {
  // Ego in the oncoming lane: the 1 s window holds 11 displacements.
  for (const auto& [speed, expected] :
       std::vector<std::pair<double, double>>{{10.0, 0.0}, {3.0, 0.5}, {1.0, 1.0}}) {
    SceneBuilder b(speed);
    b.scene.ego.pose.y = 7.0;
    b.scene.pdm_closed = StraightTrajectory(speed);
    EXPECT_EQ(Score(b.scene, StraightTrajectory(speed)).ddc, expected) << "speed " << speed;
  }
}

// --- TLC ---

TEST(TrafficLightCompliance, RedLightConnector) {
  SceneBuilder red(10.0);
  red.WithJunction(30.0, 50.0).AddLight("j_c0", LightState::kRed);
  EXPECT_EQ(Score(red.scene, StraightTrajectory(10.0)).tlc, 0.0);
  // Stopping before the junction complies.
  EXPECT_EQ(Score(red.scene, StraightTrajectory(10.0, -4.0)).tlc, 1.0);
  SceneBuilder green(10.0);
  green.WithJunction(30.0, 50.0).AddLight("j_c0", LightState::kGreen);
  EXPECT_EQ(Score(green.scene, StraightTrajectory(10.0)).tlc, 1.0);
}

TEST(TrafficLightCompliance, RedLeftTurnConnectorAtTheMouthFailsAStraightPlan) {
  SceneBuilder b(10.0);
  b.WithJunction(30.0, 50.0).AddLight("j_c1", LightState::kRed);
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0)).tlc, 0.0);
}

TEST(TrafficLightCompliance, RedTurningGreenLater) {
  SceneBuilder b(10.0);
  b.WithJunction(30.0, 50.0);
  core::TrafficLight l{"j_c0", {{0.0, LightState::kRed}, {2.0, LightState::kGreen}}};
  b.scene.traffic_lights.push_back(l);
  // The front bumper reaches x = 30 at t = 2.6 s, after the light turned green.
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0)).tlc, 1.0);
}

// --- TTC ---

TEST(TimeToCollision, ClosingOnSlowCarAheadFails) {
  SceneBuilder b(10.0);
  // 6 m gap at 10 vs 7 m/s: the 0.9 s look-ahead box reaches it.
  b.AddObject("slow", ObjectType::kVehicle, 1.461 + 2.588 + 6.0 + 2.25, 0.0, 0.0, 7.0);
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0)).ttc, 0.0);
  SceneBuilder far(10.0);
  far.AddObject("slow", ObjectType::kVehicle, 60.0, 0.0, 0.0, 10.0);
  EXPECT_EQ(Score(far.scene, StraightTrajectory(10.0)).ttc, 1.0);
}

TEST(TimeToCollision, CarBehindIsIgnoredOnceSeenBehind) {
  // Its front 5 cm behind our rear bumper, 1 m/s faster: the first box hit
  // (t = 0, 0.3 s look-ahead) has it behind, so it is ignored from then on.
  SceneBuilder b(10.0);
  b.AddObject("behind", ObjectType::kVehicle, -1.127 - 0.05 - 2.25, 0.0, 0.0, 11.0);
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0)).ttc, 1.0);
  // NAVSIM's oddity, kept: a faster car from further back is first met by a
  // look-ahead box while its centre is ahead of our (untranslated) rear axle.
  SceneBuilder c(10.0);
  c.AddObject("behind", ObjectType::kVehicle, -7.0, 0.0, 0.0, 12.0);
  EXPECT_EQ(Score(c.scene, StraightTrajectory(10.0)).ttc, 0.0);
}

// --- LK ---

TEST(LaneKeeping, LateralOffsetHeldLongerThanTwoSecondsFails) {
  SceneBuilder b(10.0);
  // Offset of 1 m reached within 1 s and held: more than 2.5 s beyond 0.5 m.
  EXPECT_EQ(Score(b.scene, LaneChangeTrajectory(10.0, 1.0, 1.0)).lk, 0.0);
  // The same offset only from 2.5 s on: at most 1.5 s beyond 0.5 m.
  EXPECT_EQ(Score(b.scene, LaneChangeTrajectory(10.0, 1.0, 0.5, 2.5)).lk, 1.0);
  EXPECT_EQ(Score(b.scene, LaneChangeTrajectory(10.0, 0.3, 1.0)).lk, 1.0);
}

TEST(LaneKeeping, IntersectionStepsNeitherCountNorReset) {
  SceneBuilder b(10.0);
  b.WithJunction(-10.0, 60.0);  // the whole drive is inside the junction
  EXPECT_EQ(Score(b.scene, LaneChangeTrajectory(10.0, 1.0, 1.0)).lk, 1.0);
}

// --- HC ---

TEST(HistoryComfort, HarshBrakeInHistoryFails) {
  SceneBuilder harsh(10.0);
  harsh.WithHistory(10.0, -6.0);
  harsh.scene.ego.ax = -6.0;
  EXPECT_EQ(Score(harsh.scene, StraightTrajectory(10.0, -4.0)).hc, 0.0);
  SceneBuilder calm(10.0);
  calm.WithHistory(10.0, 0.0);
  EXPECT_EQ(Score(calm.scene, StraightTrajectory(10.0)).hc, 1.0);
  // NAVSIM scores the human without history: always comfortable here.
  EXPECT_EQ(Score(harsh.scene, StraightTrajectory(10.0), /*with_history=*/false).hc, 1.0);
}

TEST(HistoryComfort, HarshPlanFails) {
  SceneBuilder b(10.0);
  b.WithHistory(10.0, 0.0);
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0, -6.0)).hc, 0.0);
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0, -1.0)).hc, 1.0);
}

TEST(HistoryComfort, NoHistoryIsComfortable) {
  SceneBuilder b(10.0);
  EXPECT_EQ(Score(b.scene, StraightTrajectory(10.0, -6.0)).hc, 1.0);
}

// --- Progress ---

TEST(Progress, RawProgressAlongCenterline) {
  SceneBuilder b(10.0);
  const RawScores r = Score(b.scene, StraightTrajectory(10.0));
  EXPECT_NEAR(r.progress_m, 40.0, 0.5);
  SceneBuilder stopped(0.0);
  EXPECT_NEAR(Score(stopped.scene, StraightTrajectory(0.0)).progress_m, 0.0, 1e-9);
  // Backwards motion is clipped to zero progress.
  core::Trajectory reverse;
  for (int k = 1; k <= 40; ++k) reverse.poses.push_back({-0.05 * k, 0.0, 0.0});
  EXPECT_EQ(Score(stopped.scene, reverse).progress_m, 0.0);
}

// --- Ego areas ---

TEST(EgoArea, FlagsOfABoxAcrossTwoLanes) {
  SceneBuilder b(10.0);
  SceneContext ctx(b.scene, EpdmsConfig{});
  const auto in_lane = ComputeEgoArea(ctx, EgoBox({}, 0.0, 0.0, 0.0), {1.461, 0.0});
  EXPECT_FALSE(in_lane.multiple_lanes);
  EXPECT_FALSE(in_lane.non_drivable);
  EXPECT_FALSE(in_lane.oncoming);
  const auto straddling = ComputeEgoArea(ctx, EgoBox({}, 0.0, 1.75, 0.0), {1.461, 1.75});
  EXPECT_TRUE(straddling.multiple_lanes);
  EXPECT_TRUE(straddling.oncoming);  // the centre is on a lane boundary: in no lane (strict)
  const auto off = ComputeEgoArea(ctx, EgoBox({}, 0.0, -2.0, 0.0), {1.461, -2.0});
  EXPECT_TRUE(off.non_drivable);
  const auto oncoming = ComputeEgoArea(ctx, EgoBox({}, 0.0, 7.0, 0.0), {1.461, 7.0});
  EXPECT_TRUE(oncoming.oncoming);
  EXPECT_FALSE(oncoming.non_drivable);
}

}  // namespace
}  // namespace gtrs::metrics
