#pragma once

// The expert: the simulator's own driver, the "human" of each scene. On an
// original scene it returns the logged future (`scene.human`); on synthetic
// follow-ups, which have no log, the harness lets the simulator's driver
// drive from the perturbed start and uses that (sim/evaluation.cc).

#include <stdexcept>

#include "planner/planner.h"

namespace gtrs::planner {

class ExpertPlanner : public Planner {
 public:
  std::string name() const override { return "expert"; }
  bool drives_closed_loop() const override { return false; }
  bool is_simulator_driver() const override { return true; }
  std::string closed_loop_refusal() const override {
    return "it replays the scene's logged future, and a closed-loop drive has none (the ego's "
           "future is the "
           "planner's own); use --mode two-stage";
  }
  core::Trajectory Plan(const PlannerInput& input) override {
    if (!input.scene.human)
      throw std::runtime_error("the expert needs the scene's logged future (human)");
    return *input.scene.human;
  }
};

}  // namespace gtrs::planner
