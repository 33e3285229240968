// How much of a two-stage run rendering costs: PDM-Closed drives, but asks
// for cameras, so the harness renders every scene it plans on (front, back,
// BEV, the suite's stage-2 degradations) exactly as for a sensor planner.
//
//   build/bench/perf/render_share [SUITE] [JOBS] [LIMIT] [back]
//
// With `back`, the stitched back view is rendered too (as for GTRS's
// generator); without, the front view and BEV only (GTRS's scorer).
//
// Prints gtrs-bench's table and timing line, whose last share is rendering.

#include <iostream>

#include "bench/run_command.h"
#include "planner/pdm_closed.h"
#include "scenarios/suite_io.h"
#include "sim/sumo/sumo_world.h"

namespace {

class PdmClosedWithCameras : public gtrs::planner::Planner {
 public:
  std::string name() const override { return "pdm-closed-with-cameras"; }
  bool needs_cameras() const override { return true; }
  bool needs_back_view() const override { return back; }
  gtrs::core::Trajectory Plan(const gtrs::planner::PlannerInput& in) override {
    if (!in.cameras || in.cameras->front.empty()) throw std::runtime_error("no views");
    return inner_.Plan({in.scene});
  }

 private:
  gtrs::planner::PdmClosedPlanner inner_;

 public:
  static inline bool back = false;
};

}  // namespace

int main(int argc, char** argv) {
  gtrs::bench::RegisterPlanner("pdm-closed-with-cameras",
                               [] { return std::make_unique<PdmClosedWithCameras>(); });
  gtrs::bench::RunArgs args;
  args.suite_path =
      argc > 1 ? argv[1] : std::string(GTRS_SOURCE_DIR) + "/scenarios/suites/default.json";
  args.jobs = argc > 2 ? std::atoi(argv[2]) : 1;
  args.limit = argc > 3 ? std::atoi(argv[3]) : 0;
  PdmClosedWithCameras::back = argc > 4 && std::string(argv[4]) == "back";
  args.planner = "pdm-closed-with-cameras";
  args.out_dir = "results/benchmark_render_share";
  args.progress = false;
  gtrs::bench::RunSuite(
      args, gtrs::scenarios::LoadSuite(args.suite_path),
      [](const gtrs::scenarios::Scenario& s) { return gtrs::sim::OpenSumoWorld(s); }, std::cout,
      std::cerr);
  return 0;
}
