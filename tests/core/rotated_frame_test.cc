#include "core/rotated_frame.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gtrs::core {
namespace {

TEST(RotatedFrame, TrajectoriesTurnByMinusTheta) {
  Trajectory t;
  t.poses = {{10.0, 0.0, 0.0}, {10.0, 5.0, 0.5}};
  const Trajectory r = ToRotatedFrame(t, 90.0);
  EXPECT_NEAR(r.poses[0].x, 0.0, 1e-12);
  EXPECT_NEAR(r.poses[0].y, -10.0, 1e-12);
  EXPECT_NEAR(r.poses[0].heading, -M_PI / 2, 1e-12);
  EXPECT_NEAR(r.poses[1].x, 5.0, 1e-12);
  EXPECT_NEAR(r.poses[1].y, -10.0, 1e-12);
  const Trajectory back = FromRotatedFrame(r, 90.0);
  for (size_t i = 0; i < t.poses.size(); ++i) {
    EXPECT_NEAR(back.poses[i].x, t.poses[i].x, 1e-12);
    EXPECT_NEAR(back.poses[i].y, t.poses[i].y, 1e-12);
    EXPECT_NEAR(back.poses[i].heading, t.poses[i].heading, 1e-12);
  }
}

}  // namespace
}  // namespace gtrs::core
