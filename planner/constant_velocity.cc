#include "planner/constant_velocity.h"

#include <cmath>

namespace gtrs::planner {

core::Trajectory ConstantVelocityPlanner::Plan(const PlannerInput& input) {
  const double v = std::hypot(input.scene.ego.vx, input.scene.ego.vy);
  core::Trajectory t;
  t.interval = core::kSceneDt;
  for (int k = 1; k <= core::kHorizonSteps; ++k)
    t.poses.push_back({v * k * core::kSceneDt, 0.0, 0.0});
  return t;
}

}  // namespace gtrs::planner
