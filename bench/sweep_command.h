#pragma once

// `gtrs-bench sweep --suite FILE --planner P[,P...] [--checkpoint ...]
//  (--rotation LIST | --pitch LIST | --roll LIST | --shift "DX,DY,DZ;..." |
//   --degrade "SPEC;SPEC..." | --view-size "WxH;WxH..." | --degrade-suite NAME)
//  [--mode two-stage|closed-loop] [--out DIR] [--jobs N] [--limit N]
//  [--resamples N] [--seed S] [--db FILE | --no-db]`:
// one run per setting of one rig or view axis, all on the same warmed-up
// simulator (run_command.h, view_settings), each an ordinary results folder
// DIR/<setting> (DIR/<planner>_<setting> for several planners) recorded in
// the store; then DIR/sweep.json and DIR/sweep.csv: per setting and planner
// the score, every sub-metric and the delta against the clean setting with
// compare's paired scenario-bootstrap interval. LIST is "A,B,C" or
// "FROM:TO:STEP". The clean setting (rotation 0, no shift, the suite's own
// degradations, or the first view size) is added when the list lacks it.
// --degrade-suite runs every family and severity of a corruption set on top
// of the suite's own degradations and adds DIR/corruption.csv and a
// "corruptions" block to sweep.json: per family the mean and worst score,
// the drop from clean and, with --reference SWEEP_DIR, the corruption
// error against that sweep's planner.

#include <iosfwd>
#include <string>
#include <vector>

#include "bench/results/paired_stats.h"
#include "bench/run_command.h"

namespace CLI {
class App;
}

namespace gtrs::bench {

struct SweepArgs {
  RunArgs run;  // suite, planners, mode, jobs, limit, out, store; its views are the base
  std::string rotation, pitch, roll, shift, degrade, view_size;  // exactly one axis is set,
  std::string degrade_suite;  // ... or this: a corruption set's name or file (corruptions.h)
  std::string reference;      // corruption sweeps: a reference planner's sweep folder (CE)
  results::ResampleOptions resample;
  bool allow_blind = false;  // sweep a planner that takes no cameras (a flat control)
  // Sweep shards (the same flags and --shard I/N) to join into --out
  // instead of running: each setting's folder merged (MergeShards), then the
  // curves as an unsharded sweep draws them.
  std::vector<std::string> merge;
};

// One setting of the swept axis.
struct SweepSetting {
  std::string label;  // its folder name, e.g. "rotation_-30"
  std::string value;  // as given, e.g. "-30"
  ViewArgs views;
  bool clean = false;
  std::string x;       // its place on the curves' x axis (the first axis' value)
  std::string series;  // a grid's curve, e.g. "pitch 5"; empty for one axis
};

// The settings of the axis given, or of the grid of two (the second axis
// varies slowest); throws core::InputError naming the flag for a malformed
// list, no axis or more than two.
std::vector<SweepSetting> SweepSettings(const SweepArgs& args);
// The axes given, in the settings' order ("rotation", "corruption", ...).
std::vector<std::string> SweepAxisNames(const SweepArgs& args);

// Runs the sweep, writes sweep.json and sweep.csv, prints the table;
// returns the sweep folder.
std::string RunSweep(const SweepArgs& args, const scenarios::Suite& suite,
                     const sim::WorldFactory& factory, std::ostream& out, std::ostream& progress);

void AddSweepCommand(CLI::App& app, const sim::WorldFactory& factory);

}  // namespace gtrs::bench
