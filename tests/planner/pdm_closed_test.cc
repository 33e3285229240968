#include "planner/pdm_closed.h"

#include <gtest/gtest.h>

#include "metrics/epdms.h"
#include "planner/constant_velocity.h"
#include "tests/support/scene_builder.h"

namespace gtrs::planner {
namespace {

using core::ObjectType;
using testing::SceneBuilder;

metrics::MetricScores ScorePlan(core::Scene scene, const core::Trajectory& plan) {
  scene.candidates = {};
  scene.candidates.interval = plan.interval;
  scene.candidates.num_poses = static_cast<int>(plan.poses.size());
  scene.candidates.poses = plan.poses;
  scene.pdm_closed = plan;
  metrics::ScoreOptions options;
  options.human_filter = false;
  return metrics::ScoreScene(scene, options).candidates.at(0);
}

TEST(PdmClosed, DrivesAtTheSpeedLimitOnAFreeRoad) {
  SceneBuilder b(13.0);
  PdmClosedPlanner planner;
  const core::Trajectory plan = planner.Plan({b.scene});
  ASSERT_EQ(plan.poses.size(), 40u);
  EXPECT_EQ(planner.last_proposals().size(), 15u);
  EXPECT_EQ(planner.last_proposals()[planner.last_choice()].target_speed_mps, 13.9);
  EXPECT_EQ(planner.last_proposals()[planner.last_choice()].lateral, 0);
  EXPECT_GT(plan.poses.back().x, 45.0);
  EXPECT_NEAR(plan.poses.back().y, 0.0, 1e-9);
  const metrics::MetricScores s = ScorePlan(b.scene, plan);
  EXPECT_EQ(s.nc, 1.0);
  EXPECT_EQ(s.dac, 1.0);
  EXPECT_EQ(s.lk, 1.0);
}

TEST(PdmClosed, StopsBehindAStoppedCar) {
  SceneBuilder b(10.0);
  b.AddObject("stopped", ObjectType::kVehicle, 35.0, 0.0, 0.0, 0.0);
  PdmClosedPlanner planner;
  const core::Trajectory plan = planner.Plan({b.scene});
  // Front bumper (rear axle + 4.049) short of the car's rear (35 - 2.25).
  EXPECT_LT(plan.poses.back().x + 4.049, 35.0 - 2.25);
  const metrics::MetricScores s = ScorePlan(b.scene, plan);
  EXPECT_EQ(s.nc, 1.0);
  // Constant velocity drives into it.
  ConstantVelocityPlanner cv;
  EXPECT_EQ(ScorePlan(b.scene, cv.Plan({b.scene})).nc, 0.0);
}

TEST(PdmClosed, FollowsASlowerLeadWithoutHittingIt) {
  SceneBuilder b(10.0);
  b.AddObject("lead", ObjectType::kVehicle, 20.0, 0.0, 0.0, 5.0);
  PdmClosedPlanner planner;
  const core::Trajectory plan = planner.Plan({b.scene});
  EXPECT_EQ(ScorePlan(b.scene, plan).nc, 1.0);
  EXPECT_LT(plan.poses.back().x, 20.0 + 20.0 - 2.25 - 4.049);
}

TEST(PdmClosed, StopsForARedLight) {
  SceneBuilder b(10.0);
  b.WithJunction(40.0, 60.0).AddLight("j_c0", core::LightState::kRed);
  PdmClosedPlanner planner;
  const core::Trajectory plan = planner.Plan({b.scene});
  EXPECT_LT(plan.poses.back().x + 4.049, 40.0);
  EXPECT_EQ(ScorePlan(b.scene, plan).tlc, 1.0);
  SceneBuilder green(10.0);
  green.WithJunction(40.0, 60.0).AddLight("j_c0", core::LightState::kGreen);
  EXPECT_GT(planner.Plan({green.scene}).poses.back().x + 4.049, 40.0);
}

TEST(PdmClosed, UsesOnlyTheCurrentStateOfObjects) {
  // A car that the log shows leaving the lane at t = 1 s is, to PDM-Closed,
  // still in the lane at its current velocity (constant-velocity forecast).
  SceneBuilder b(10.0);
  core::SceneObject o;
  o.id = "leaving";
  o.length = 4.5;
  o.width = 1.8;
  o.states = {{0.0, {35.0, 0.0, 0.0}, 0.0, 0.0}, {1.0, {35.0, 20.0, 0.0}, 0.0, 0.0}, {4.0, {35.0, 20.0, 0.0}, 0.0, 0.0}};
  b.scene.objects.push_back(o);
  PdmClosedPlanner planner;
  EXPECT_LT(planner.Plan({b.scene}).poses.back().x + 4.049, 35.0 - 2.25);
  const core::Scene f = ForecastScene(b.scene, 50.0, planner.last_centerline());
  ASSERT_EQ(f.objects.size(), 1u);
  EXPECT_EQ(f.objects[0].states.back().pose.y, 0.0);
}

TEST(PdmClosed, EmergencyBrakeWhenACollisionCannotBeAvoided) {
  SceneBuilder b(4.0);
  b.AddObject("wall", ObjectType::kVehicle, 4.049 + 2.25 + 0.8, 0.0, 0.0, 0.0);
  PdmClosedPlanner planner;
  const core::Trajectory plan = planner.Plan({b.scene});
  EXPECT_EQ(planner.last_choice(), -1);
  // Straight ahead at a constant correcting speed: 11/10 (v - 4.05) < 0 here.
  EXPECT_NEAR(plan.poses[0].x, 1.1 * (4.0 - 4.05) * 0.1, 1e-12);
  EXPECT_EQ(plan.poses[0].y, 0.0);
}

TEST(PdmClosed, IsDeterministic) {
  SceneBuilder b(9.0);
  b.WithJunction(40.0, 60.0);
  b.AddObject("lead", ObjectType::kVehicle, 25.0, 0.0, 0.0, 6.0);
  b.AddObject("side", ObjectType::kVehicle, 10.0, 3.5, 0.0, 9.0);
  PdmClosedPlanner p1, p2;
  const core::Trajectory a = p1.Plan({b.scene}), c = p2.Plan({b.scene});
  ASSERT_EQ(a.poses.size(), c.poses.size());
  for (size_t i = 0; i < a.poses.size(); ++i) {
    EXPECT_EQ(a.poses[i].x, c.poses[i].x);
    EXPECT_EQ(a.poses[i].y, c.poses[i].y);
  }
}

TEST(ConstantVelocity, KeepsSpeedAndHeading) {
  SceneBuilder b(7.0);
  ConstantVelocityPlanner cv;
  const core::Trajectory t = cv.Plan({b.scene});
  ASSERT_EQ(t.poses.size(), 40u);
  EXPECT_NEAR(t.poses.back().x, 28.0, 1e-12);
  EXPECT_EQ(t.poses.back().heading, 0.0);
}

}  // namespace
}  // namespace gtrs::planner
