// The driving command from the route: left, straight, right, unknown.

#include "planner/driving_command.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/scene_builder.h"

namespace gtrs::planner {
namespace {

core::Scene RouteScene(double turn_sign) {
  testing::SceneBuilder b;
  b.scene.route.centerline.clear();
  // 20 m straight, then a quarter circle of 15 m radius to the left or right.
  for (int i = 0; i <= 20; ++i) b.scene.route.centerline.push_back({double(i), 0.0, 0.0});
  for (int i = 1; i <= 30; ++i) {
    const double a = i * (M_PI / 2) / 30;
    b.scene.route.centerline.push_back(
        {20.0 + 15.0 * std::sin(a), turn_sign * 15.0 * (1 - std::cos(a)), turn_sign * a});
  }
  return b.scene;
}

TEST(DrivingCommand, FromTheRouteAhead) {
  EXPECT_EQ(CommandFromRoute(RouteScene(1.0)), DrivingCommand::kLeft);
  EXPECT_EQ(CommandFromRoute(RouteScene(-1.0)), DrivingCommand::kRight);
  testing::SceneBuilder straight;  // the builder's route runs along y = 0
  EXPECT_EQ(CommandFromRoute(straight.scene), DrivingCommand::kStraight);
  straight.scene.route.centerline.clear();
  EXPECT_EQ(CommandFromRoute(straight.scene), DrivingCommand::kUnknown);
  EXPECT_STREQ(DrivingCommandName(DrivingCommand::kRight), "right");
}

}  // namespace
}  // namespace gtrs::planner
