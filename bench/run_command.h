#pragma once

// `gtrs-bench run --suite FILE --planner NAME [--mode two-stage]
//  [--traffic reactive|log-replay] [--jobs N] [--out DIR] [--no-human-filter]
//  [--rotation DEG] [--pitch DEG] [--roll DEG] [--shift DX,DY,DZ]
//  [--degrade SPEC] [--view-size WxH]`:
// every scenario of the suite in worker processes (one simulator each), then
// results/<...>/manifest.json, scenes.csv, summary.json, timing.json and the
// table of the GTRS paper's shape.

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "bench/workers.h"
#include "planner/planner.h"
#include "sim/render/sensors.h"
#include "scenarios/scenario.h"
#include "sim/evaluation.h"


namespace gtrs::bench {

// How the camera views are made, for planners that need cameras (sim/render).
struct ViewArgs {
  double rotation_deg = 0.0;         // the rig's yaw perturbation (positive: left)
  double pitch_deg = 0.0, roll_deg = 0.0;
  std::string shift;                 // "DX,DY,DZ" metres in the ego frame; empty: none
  std::string degrade;               // a spec for every scene; empty: the suite's per-stage specs
  std::string view_size = "512x128"; // stitched views, WIDTHxHEIGHT
};

// Options for learned planners (gtrs-dense).
struct PlannerArgs {
  std::string checkpoint = "data/models/gtrs_dense";  // a `gtrs-bench train` folder
  std::string vocab = "data/vocab/train_8192.npy";     // the candidates: the shipped V_L
  std::string variant = "gtrs-dense";                 // selection weights
  int candidate_block = -1;  // candidate attention blocks (GtrsDenseOptions): -1 as trained, 0 whole set
  int view_width = 512, view_height = 128;            // the run's views (a TorchScript scorer takes these)
};

struct RunArgs {
  std::string suite_path;
  std::string planner = "pdm-closed";
  std::string mode = "two-stage";
  std::string traffic = "reactive";  // or "log-replay"
  int jobs = DefaultJobs();  // worker processes: the machine's cores
  std::string out_dir;               // default: results/<suite>_<planner>_<mode>
  bool human_filter = true;
  int limit = 0;                     // first N scenarios only (0: all)
  bool progress = true;              // a progress bar on standard error
  std::string diagnostics_dir;       // closed loop: per-plan diagnostics (sim::EvalOptions)
  ViewArgs views;
  PlannerArgs planner_args;
};

// The planners the CLI knows: pdm-closed, constant-velocity, expert, and
// any registered with RegisterPlanner (a library adds its own by name).
std::unique_ptr<planner::Planner> MakePlanner(const std::string& name, const PlannerArgs& args = {});
// Every registered planner's name, sorted.
std::vector<std::string> PlannerNames();
void RegisterPlanner(const std::string& name, std::function<std::unique_ptr<planner::Planner>()> make);
void RegisterPlanner(const std::string& name,
                     std::function<std::unique_ptr<planner::Planner>(const PlannerArgs&)> make);

// The git revision the harness was built from.
const char* HarnessRevision();

// The camera-view settings of a run: the rig rotation, the view size and
// each stage's degradation spec (the suite's unless --degrade overrides
// both). Throws core::InputError naming the flag or the suite field.
render::SensorOptions SensorOptionsFor(const ViewArgs& args, const scenarios::Suite& suite);

// Checks the arguments (throws core::InputError), runs the suite with worlds
// from `factory` and writes the results folder; returns it.
std::string RunSuite(const RunArgs& args, const scenarios::Suite& suite, const sim::WorldFactory& factory,
                     std::ostream& out, std::ostream& progress);

// The results-folder files, from scenario results in suite order.
std::string ScenesCsv(const std::vector<sim::ScenarioResult>& results);
std::string SummaryJson(const std::vector<sim::ScenarioResult>& results, const std::string& suite_name,
                        const std::string& planner);
std::string TableText(const std::vector<sim::ScenarioResult>& results, const std::string& planner);

}  // namespace gtrs::bench
