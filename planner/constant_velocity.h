#pragma once

// Constant velocity: keeps the current speed and heading for 4 s, the
// simplest baseline (NAVSIM's ConstantVelocityAgent).

#include "planner/planner.h"

namespace gtrs::planner {

class ConstantVelocityPlanner : public Planner {
 public:
  std::string name() const override { return "constant-velocity"; }
  core::Trajectory Plan(const PlannerInput& input) override;
};

}  // namespace gtrs::planner
