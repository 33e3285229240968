#include "planner/driving_command.h"

#include <cmath>
#include <vector>

namespace gtrs::planner {

const char* DrivingCommandName(DrivingCommand c) {
  switch (c) {
    case DrivingCommand::kLeft:
      return "left";
    case DrivingCommand::kStraight:
      return "straight";
    case DrivingCommand::kRight:
      return "right";
    case DrivingCommand::kUnknown:
      return "unknown";
  }
  return "unknown";
}

DrivingCommand CommandFromRoute(const core::Scene& scene) {
  const auto& line = scene.route.centerline;
  if (line.size() < 2) return DrivingCommand::kUnknown;
  std::vector<core::Vec2> points;
  points.reserve(line.size());
  for (const core::Pose2& p : line) points.push_back({p.x, p.y});
  const core::Polyline route(points);
  const core::Vec2 ego{scene.ego.pose.x, scene.ego.pose.y};
  const double s0 = route.Project(ego);
  if (route.length() - s0 < 1.0) return DrivingCommand::kUnknown;
  // The point `kCommandLookaheadM` on (or the route's end).
  double target = std::min(route.length(), s0 + kCommandLookaheadM), acc = 0.0;
  core::Vec2 ahead = points.back();
  for (size_t i = 1; i < points.size(); ++i) {
    const double l = core::Norm(points[i] - points[i - 1]);
    if (acc + l >= target) {
      const double f = l > 0.0 ? (target - acc) / l : 0.0;
      ahead = points[i - 1] + f * (points[i] - points[i - 1]);
      break;
    }
    acc += l;
  }
  const double c = std::cos(scene.ego.pose.heading), s = std::sin(scene.ego.pose.heading);
  const double lateral = -s * (ahead.x - ego.x) + c * (ahead.y - ego.y);
  if (lateral > kCommandLateralM) return DrivingCommand::kLeft;
  if (lateral < -kCommandLateralM) return DrivingCommand::kRight;
  return DrivingCommand::kStraight;
}

}  // namespace gtrs::planner
