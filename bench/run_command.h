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

#include "bench/planners.h"
#include "bench/workers.h"
#include "planner/planner.h"
#include "scenarios/scenario.h"
#include "sim/evaluation.h"
#include "sim/render/sensors.h"

namespace CLI {
class App;
}

namespace gtrs::bench {

// How the camera views are made, for planners that need cameras (sim/render).
struct ViewArgs {
  double rotation_deg = 0.0;  // the rig's yaw perturbation (positive: left)
  double pitch_deg = 0.0, roll_deg = 0.0;
  std::string shift;                  // "DX,DY,DZ" metres in the ego frame; empty: none
  std::string degrade;                // a spec for every scene; empty: the suite's per-stage specs
  std::string corruption;             // a spec applied after either stage's (a corruption setting)
  std::string view_size = "512x128";  // stitched views, WIDTHxHEIGHT
};

struct RunArgs {
  std::string suite_path;
  std::string planner = "pdm-closed";
  std::string mode = "two-stage";
  std::string traffic = "reactive";  // or "log-replay"
  int jobs = DefaultJobs();          // worker processes: the machine's cores
  std::string out_dir;               // default: results/<suite>_<planner>_<mode>
  bool human_filter = true;
  double planner_budget_s = 5.0;   // a slower plan is a planner failure (sim::EvalOptions)
  double planner_memory_mb = 0.0;  // address space a planner call may add; 0: no limit
  double planner_grace_s = 30.0;   // a hung planner is stopped this long past its budget (no flag:
                                   // tests shorten it)
  std::string metric = "navsim-v2-epdms";  // metric versions, comma-separated (metric_version.h)
  int limit = 0;                           // first N scenarios only (0: all)
  bool progress = true;                    // a progress bar on standard error
  std::string diagnostics_dir;             // closed loop: per-plan diagnostics (sim::EvalOptions)
  std::string db;  // the results store to record the run in; empty: none (the CLI's default:
                   // results/gtrs-bench.sqlite, bench/results/store.h)
  ViewArgs views;
  // Several view settings, each with its label (`gtrs-bench sweep`): every
  // planner is evaluated with each, into --out/<label>; empty: `views`.
  std::vector<std::pair<std::string, ViewArgs>> view_settings;
  PlannerArgs planner_args;
  // "I/N": only the scenarios ShardOf assigns to shard I of N (0 <= I < N);
  // each entry's folder then also holds kShardFile for `gtrs-bench merge`
  // (a sweep's entries: `sweep --merge`). Empty: all.
  std::string shard;
  bool mpi = false;  // --mpi: spread over MPI ranks (bench/mpi/mpi_run.h)
};

// Sharded runs: a scenario's shard is a hash of its name (the first 8
// bytes of its SHA-256, big-endian, modulo N), so the assignment does not
// depend on the suite's order, the job count or the machine.
struct ShardSpec {
  int index = 0, count = 1;
};
ShardSpec ParseShard(const std::string& spec);  // "" -> 0/1; bad input: core::InputError
int ShardOf(const std::string& scenario, int count);
inline constexpr const char* kShardFile = "shard.json";
inline constexpr const char* kShardFormat = "gtrs-shard/1";

// Joins the folders of the N shards of one run into `out_dir`: scenes.csv,
// plans.csv and summary.json byte-identical to the unsharded run's;
// manifest.json too, but for the first shard's job count and
// "merged_shards": N; timing.json sums the shards' time. Refuses
// (core::InputError) a folder that is no shard, shards of another run
// (suite, planner, options, revision: the differences named), a missing or
// repeated shard. Records the merged run in `db` unless empty.
void MergeShards(const std::vector<std::string>& dirs, const std::string& out_dir,
                 const std::string& db, std::ostream& out);

// The camera-view settings of a run: the rig rotation, the view size and
// each stage's degradation spec (the suite's unless --degrade overrides
// both). Throws core::InputError naming the flag or the suite field.
render::SensorOptions SensorOptionsFor(const ViewArgs& args, const scenarios::Suite& suite);

// --mode open-loop, what a scene-level check needs: the stage-1 scenes of
// the expert's drive only, scored against the log without rollouts or
// stage 2 (two-stage with log-replay traffic and navsim-v2-epdms-one-stage).
// Other modes pass unchanged; another --metric is refused.
RunArgs ResolveOpenLoop(RunArgs args);

// Checks the arguments (throws core::InputError), runs the suite with worlds
// from `factory` and writes the results folder; returns it.
// `folders`, when given, receives each entry's results folder in order
// (view settings, then planners, then checkpoints).
std::string RunSuite(const RunArgs& args, const scenarios::Suite& suite,
                     const sim::WorldFactory& factory, std::ostream& out, std::ostream& progress,
                     std::vector<std::string>* folders = nullptr);

// The results folder of each entry RunSuite(args, suite) would evaluate,
// in the order it reports them (view settings, then planners, then
// checkpoints); builds the planners to name them, runs nothing.
std::vector<std::string> EntryFolders(const RunArgs& args, const scenarios::Suite& suite);

// A two-stage run's summary and printed table, from scenario results in
// suite order (the folder itself: bench/results/run_folder.h).
// Per metric version (EvalOptions::metrics order): a one-stage version
// reports the stage-1 mean only; the table has one block per version.
nlohmann::ordered_json SummaryJson(const std::vector<sim::ScenarioResult>& results,
                                   const std::string& suite_name, const std::string& planner,
                                   const std::vector<metrics::MetricVersion>& metrics = {
                                       metrics::MetricVersion::kEpdms});
std::string TableText(const std::vector<sim::ScenarioResult>& results, const std::string& planner,
                      const std::vector<metrics::MetricVersion>& metrics = {
                          metrics::MetricVersion::kEpdms});

// `gtrs-bench merge SHARD_DIR... --out DIR` (MergeShards).
void AddMergeCommand(CLI::App& app);

// The learned planners' flags `run` and `sweep` share (members and their
// weights, generator, proposals, vocabulary, variant, --refined, blocks).
void AddLearnedPlannerOptions(CLI::App& cmd, PlannerArgs& args);

// The camera-view flags `run` and `render` share.
void AddViewOptions(CLI::App& cmd, ViewArgs& v);
// --planner-budget-s and --planner-memory-mb (`run` and `sweep`).
void AddPlannerLimitOptions(CLI::App& cmd, RunArgs& args);

// Adds `gtrs-bench run` and its flags to `app`; its runs use worlds from `factory`.
// Runs a suite some other way than RunSuite (over MPI ranks: bench/mpi/).
using SuiteRunner =
    std::function<void(const RunArgs&, const scenarios::Suite&, const sim::WorldFactory&,
                       std::ostream& out, std::ostream& progress)>;
// With `over_mpi`, `run` also takes --mpi and hands such runs to it.
void AddRunCommand(CLI::App& app, const sim::WorldFactory& factory,
                   const SuiteRunner& over_mpi = nullptr);

}  // namespace gtrs::bench
