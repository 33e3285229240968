#pragma once

// Planners on the diffusion-policy generator (diffusion_policy.h):
// `gtrs-dp-random` draws the scene's proposals and takes one of them at
// random, the GTRS paper's "DP w/o scorer" row. The pick and the noise are
// seeded by the scene's token, so a rerun plans the same. GeneratorInput is
// what gtrs-dense feeds the generator for V_dp as well.

#include <cstdint>
#include <memory>
#include <string>

#include "planner/gtrs/diffusion_policy.h"
#include "planner/planner.h"

namespace gtrs::planner {

// The generator's condition from a planner input: the views (the back one
// when the generator takes it) and the status. Throws std::runtime_error
// for missing views or views of another size than the generator's.
DpInput GeneratorInput(const DiffusionPolicy& generator, const planner::PlannerInput& input,
                       const std::string& planner_name);

struct GtrsDpOptions {
  std::string generator_dir;  // a generator training folder
  int proposals = 100;
  uint64_t seed = 0;
  int threads = 1;  // libtorch threads
};

class GtrsDpRandomPlanner : public planner::Planner {
 public:
  explicit GtrsDpRandomPlanner(const GtrsDpOptions& options);
  ~GtrsDpRandomPlanner() override;
  std::string name() const override { return "gtrs-dp-random"; }
  bool needs_cameras() const override { return true; }
  bool needs_back_view() const override;
  core::Trajectory Plan(const planner::PlannerInput& input) override;
  const DiffusionPolicy& generator() const { return *generator_; }

 private:
  std::unique_ptr<DiffusionPolicy> generator_;
  GtrsDpOptions options_;
};

}  // namespace gtrs::planner
