#include "metrics/tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "metrics/epdms.h"
#include "tests/support/scene_builder.h"

namespace gtrs::metrics {
namespace {

using testing::StraightTrajectory;

TrackedStates TrackFrom(const core::EgoState& ego, const core::Trajectory& t) {
  TrackedStates s;
  DefaultTracker().Track(
      ego,
      InterpolateTrajectory(ego.pose, t.poses.data(), static_cast<int>(t.poses.size()), t.interval),
      &s);
  return s;
}

TEST(Interpolation, CoarseTrajectoryIsLinearOnTheGrid) {
  core::EgoState ego;
  ego.pose = {10.0, 5.0, std::numbers::pi / 2};
  const core::Trajectory t = StraightTrajectory(10.0, 0.0, 0.0, 8, 0.5);
  const ReferenceStates ref = InterpolateTrajectory(ego.pose, t.poses.data(), 8, 0.5);
  // Ego frame x forward = global +y here.
  for (int i = 0; i < kNumStates; ++i) {
    EXPECT_NEAR(ref[i].x, 10.0, 1e-9);
    EXPECT_NEAR(ref[i].y, 5.0 + 1.0 * i, 1e-9) << i;
  }
}

TEST(Interpolation, HeadingTakesTheShortArc) {
  core::EgoState ego;
  ego.pose = {0.0, 0.0, 3.0};
  core::Trajectory t;
  t.interval = 0.5;
  for (int k = 1; k <= 8; ++k) t.poses.push_back({0.0, 0.0, 0.5});  // 3.5 rad: across +-pi
  const ReferenceStates ref = InterpolateTrajectory(ego.pose, t.poses.data(), 8, 0.5);
  EXPECT_NEAR(ref[1].heading, 3.1, 1e-9);
  EXPECT_NEAR(core::NormalizeAngle(ref[5].heading - 3.5), 0.0, 1e-9);
}

TEST(Tracker, FollowsStraightConstantSpeedWithinCentimetres) {
  core::EgoState ego;
  ego.vx = 10.0;
  const TrackedStates s = TrackFrom(ego, StraightTrajectory(10.0));
  for (int i = 0; i < kNumStates; ++i) {
    EXPECT_NEAR(s.x[i], 10.0 * i * kDt, 0.02) << i;
    EXPECT_NEAR(s.y[i], 0.0, 1e-9);
    EXPECT_NEAR(s.vx[i], 10.0, 0.01);
  }
}

TEST(Tracker, FollowsAStraightLineAtAnyHeading) {
  core::EgoState ego;
  ego.pose = {3.0, -2.0, -2.2};
  ego.vx = 8.0;
  const TrackedStates s = TrackFrom(ego, StraightTrajectory(8.0));
  const double dist = std::hypot(s.x[40] - 3.0, s.y[40] + 2.0);
  EXPECT_NEAR(dist, 32.0, 0.05);
  EXPECT_NEAR(core::NormalizeAngle(s.heading[40] + 2.2), 0.0, 1e-6);
}

TEST(Tracker, StopRequestStops) {
  core::EgoState ego;
  ego.vx = 5.0;
  // Brake at 2.5 m/s^2: standstill at x = 5 m after 2 s, then stay.
  const TrackedStates s = TrackFrom(ego, StraightTrajectory(5.0, -2.5));
  EXPECT_LT(s.vx[40], 0.2);
  EXPECT_GT(s.vx[40], -0.05);
  // NAVSIM's tracker overshoots the stop point (by about 1.7 m here).
  EXPECT_GT(s.x[40], 5.0);
  EXPECT_LT(s.x[40], 7.5);
  // A standing ego with a standing plan stays put (P controller branch).
  core::EgoState standing;
  const TrackedStates z = TrackFrom(standing, StraightTrajectory(0.0));
  EXPECT_NEAR(z.x[40], 0.0, 1e-9);
  EXPECT_NEAR(z.vx[40], 0.0, 1e-9);
}

TEST(Tracker, LagsAndOvershootsALaneChangeAsNavsim) {
  core::EgoState ego;
  ego.vx = 10.0;
  const TrackedStates s = TrackFrom(ego, testing::LaneChangeTrajectory(10.0, 3.5, 2.5));
  // The LQR tracker lags the reference mid-manoeuvre and overshoots it after.
  EXPECT_LT(s.y[15], 3.5 * 0.5);
  double max_y = 0.0;
  for (int i = 0; i < kNumStates; ++i) max_y = std::max(max_y, s.y[i]);
  EXPECT_GT(max_y, 3.5);
}

TEST(Tracker, IsDeterministic) {
  core::EgoState ego;
  ego.vx = 7.0;
  ego.ax = 0.5;
  const core::Trajectory t = testing::LaneChangeTrajectory(7.0, 2.0, 2.0);
  const TrackedStates a = TrackFrom(ego, t);
  const TrackedStates b = TrackFrom(ego, t);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.heading, b.heading);
}

TEST(Tracker, KeepsTheTrigonometryOfEveryHeadingItWrote) {
  // The sub-metrics take these instead of computing them: they must be the
  // very values of std::cos and std::sin, for every state, the last too.
  core::EgoState ego;
  ego.vx = 7.0;
  ego.pose.heading = 2.9;  // turning through +-pi
  const TrackedStates s = TrackFrom(ego, testing::LaneChangeTrajectory(7.0, 3.0, 2.0));
  ASSERT_TRUE(s.trig_valid);
  bool turned = false;
  for (int t = 0; t < kNumStates; ++t) {
    EXPECT_EQ(s.cos_heading[t], std::cos(s.heading[t])) << t;
    EXPECT_EQ(s.sin_heading[t], std::sin(s.heading[t])) << t;
    turned |= s.heading[t] != s.heading[0];
  }
  EXPECT_TRUE(turned);
  EXPECT_FALSE(TrackedStates{}.trig_valid);  // hand-built states compute their own
}

TEST(Tracker, YawRateFollowsTheSteeringAngle) {
  core::EgoState ego;
  ego.vx = 6.0;
  const TrackedStates s = TrackFrom(ego, testing::LaneChangeTrajectory(6.0, 2.0, 2.0));
  const double wb = TrackerParams{}.wheel_base_m;
  for (int i = 1; i < kNumStates; ++i) {
    EXPECT_NEAR(s.yaw_rate[i], s.vx[i] * std::tan(s.steering[i]) / wb, 1e-12);
    EXPECT_NEAR(s.yaw_acc[i], (s.yaw_rate[i] - s.yaw_rate[i - 1]) / kDt, 1e-9);
    EXPECT_LE(std::abs(s.steering[i]), TrackerParams{}.max_steering_rad);
  }
}

}  // namespace
}  // namespace gtrs::metrics

namespace gtrs::metrics {
namespace {

// Parity with NAVSIM's formulation in NumPy (tools/make_tracker_fixtures.py):
// pinv-solved profile fits and batch lateral LQR products.
// A driven car keeps its steering from one plan to the next (closed loop).
// Starting each 0.5-s plan with straight wheels made the ego run wide in
// every curve; NAVSIM's scoring still starts straight.
TEST(Tracker, DrivingTrackerStartsFromTheEgosSteering) {
  constexpr double kRadius = 15.0, kSpeed = 10.0;
  core::EgoState ego;
  ego.vx = kSpeed;
  ego.steering_angle = std::atan(ego.vehicle.wheel_base / kRadius);  // steady state on the arc
  core::Trajectory arc;  // left arc about (0, R), ego frame
  arc.interval = 0.5;
  for (int k = 1; k <= 8; ++k) {
    const double a = kSpeed * k * arc.interval / kRadius;
    arc.poses.push_back({kRadius * std::sin(a), kRadius * (1.0 - std::cos(a)), a});
  }
  const ReferenceStates ref = InterpolateTrajectory(ego.pose, arc.poses.data(), 8, 0.5);
  TrackedStates straight, driven;
  DefaultTracker().Track(ego, ref, &straight);
  DrivingTracker().Track(ego, ref, &driven);
  EXPECT_EQ(straight.steering[0], 0.0);
  EXPECT_DOUBLE_EQ(driven.steering[0], ego.steering_angle);
  EXPECT_NEAR(driven.yaw_rate[0], kSpeed / kRadius, 1e-9);
  // Distance from the arc after the 0.5 s a closed-loop plan is driven.
  const auto off_arc = [&](const TrackedStates& s, int k) {
    return std::abs(std::hypot(s.x[k], s.y[k] - kRadius) - kRadius);
  };
  EXPECT_LT(off_arc(driven, 5), 0.25);
  EXPECT_GT(off_arc(straight, 5), 0.5);
  EXPECT_LT(off_arc(driven, 5), 0.3 * off_arc(straight, 5));
  // The scoring tracker ignores the ego's steering: same as from straight wheels.
  core::EgoState wheels_straight = ego;
  wheels_straight.steering_angle = 0.0;
  TrackedStates scored;
  DefaultTracker().Track(wheels_straight, ref, &scored);
  for (int k = 0; k < kNumStates; ++k) EXPECT_EQ(scored.x[k], straight.x[k]) << k;
}

TEST(Tracker, MatchesNavsimsOwnSimulator) {
  std::ifstream in(std::string(GTRS_TEST_FIXTURES) + "/tracker/cases.json");
  ASSERT_TRUE(in) << "missing tracker fixtures";
  const nlohmann::json doc = nlohmann::json::parse(in);
  ASSERT_GE(doc["cases"].size(), 10u);
  double worst = 0.0;
  for (const auto& c : doc["cases"]) {
    const auto& e = c["ego"];
    core::EgoState ego;
    ego.pose = {e[0], e[1], e[2]};
    ego.vx = e[3];
    ego.vy = e[4];
    ego.ax = e[5];
    ego.ay = e[6];
    if (c.contains("wheel_base")) ego.vehicle.wheel_base = c["wheel_base"];
    ReferenceStates ref;
    for (int i = 0; i < kNumStates; ++i)
      ref[i] = {c["reference"][i][0], c["reference"][i][1], c["reference"][i][2]};
    TrackedStates s;
    DefaultTracker().Track(ego, ref, &s);
    const std::array<const std::array<double, kNumStates>*, 11> cols = {
        &s.x,  &s.y,        &s.heading,       &s.vx,       &s.vy,     &s.ax,
        &s.ay, &s.steering, &s.steering_rate, &s.yaw_rate, &s.yaw_acc};
    for (int i = 0; i < kNumStates; ++i) {
      for (int k = 0; k < 11; ++k) {
        const double expected = c["states"][i][k];
        const double got = (*cols[k])[i];
        const double err =
            k == 2 ? std::abs(core::NormalizeAngle(got - expected)) : std::abs(got - expected);
        worst = std::max(worst, err);
        ASSERT_LT(err, 1e-7) << c["name"] << " state " << i << " column " << doc["columns"][k];
      }
    }
  }
  std::printf("tracker parity: worst deviation %.3g\n", worst);
}

}  // namespace
}  // namespace gtrs::metrics
