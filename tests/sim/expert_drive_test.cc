// Vocabulary material from recorded drives: every vehicle's 4-s future in
// its own frame, windows across a gap in view left out.

#include "sim/expert_drive.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gtrs::sim {
namespace {

std::vector<Snapshot> Timeline() {
  std::vector<Snapshot> t;
  for (int k = 0; k < 60; ++k) {
    Snapshot s;
    s.time_s = 0.1 * k;
    s.ego.rear_axle = {1.0 * k, 0.0, 0.0};  // 10 m/s east
    if (k != 30) {                          // the car drops out of view for one step
      ObjectSnapshot car;
      car.id = "car";
      car.length = 4.0;
      car.center = {50.0, 0.5 * k, M_PI / 2};  // 5 m/s north
      s.objects.push_back(car);
    }
    ObjectSnapshot walker;
    walker.id = "walker";
    walker.type = core::ObjectType::kPedestrian;
    walker.center = {0.0, 0.1 * k, 0.0};
    s.objects.push_back(walker);
    t.push_back(s);
  }
  return t;
}

TEST(DriveTrajectories, EveryVehicleInItsOwnFrame) {
  const std::vector<core::Trajectory> out = DriveTrajectories(Timeline(), 5);
  // Ego: windows at 0, 5, 10, 15 (each needs 40 steps after it). The car:
  // only windows that do not span step 30: none starts before 30 and ends
  // after it, so the start at 0 (steps 1..40) is out too; starts >= 31 need
  // to end by 59: none. Pedestrians are not vehicles.
  ASSERT_EQ(out.size(), 4u);
  for (const core::Trajectory& t : out) {
    ASSERT_EQ(t.poses.size(), 40u);
    EXPECT_DOUBLE_EQ(t.interval, 0.1);
    for (int j = 0; j < 40; ++j) {
      EXPECT_NEAR(t.poses[j].x, 1.0 * (j + 1), 1e-12);
      EXPECT_NEAR(t.poses[j].y, 0.0, 1e-12);
      EXPECT_NEAR(t.poses[j].heading, 0.0, 1e-12);
    }
  }
  // Without the gap the car's own frame shows it driving straight ahead.
  std::vector<Snapshot> full = Timeline();
  ObjectSnapshot car;
  car.id = "car";
  car.length = 4.0;
  car.center = {50.0, 15.0, M_PI / 2};
  full[30].objects.push_back(car);
  const std::vector<core::Trajectory> both = DriveTrajectories(full, 5);
  ASSERT_EQ(both.size(), 8u);
  EXPECT_NEAR(both[4].poses[39].x, 20.0, 1e-9);  // 40 steps at 0.5 m
  EXPECT_NEAR(both[4].poses[39].y, 0.0, 1e-9);
}

}  // namespace
}  // namespace gtrs::sim
