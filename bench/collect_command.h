#pragma once

// `gtrs-bench collect --suite FILE --vocab FILE --out DIR [--jobs N]
//  [--frame-interval-s 1.0] [--rotations DEG,DEG,...] [--back]
//  [--threads N] [--view-size WxH] [--degrade SPEC] [--scenes] [--limit N] [--shard I/N]`:
// a GTRS training dataset (planner/gtrs/dataset.h). Each scenario's expert
// drive (log replay) gives frames at t0, t0 + interval, ... t0 + duration;
// per frame the rendered views, the ego status and driving command, the
// expert's future, and the labels NC, DAC, DDC, TLC, EP, TTC, LK, HC of
// every vocabulary trajectory, scored as GTRS labels its data: human filter
// on, EP against PDM-Closed on the same scene. Each `--rotations` angle adds
// a view rendered with the rig turned by it and the labels of the
// vocabulary read in that rotated frame (GTRS-Aug). A scenario's shard is
// written whole at its end, so a rerun into the same folder skips finished
// scenarios and gives the same files as an uninterrupted run; a folder of
// another suite, vocabulary or options is refused. `--scenes` also writes
// each frame's scene (`scenes/<token>.json`) for auditing labels with
// `gtrs-bench score`.

#include <iosfwd>
#include <string>
#include <vector>

#include "bench/run_command.h"
#include "bench/workers.h"
#include "scenarios/scenario.h"
#include "sim/evaluation.h"

namespace CLI {
class App;
}

namespace gtrs::bench {

struct CollectArgs {
  std::string suite_path, vocab_path, out_dir;
  int jobs = DefaultJobs();  // worker processes: the machine's cores
  int threads = 1;           // scoring threads per worker
  double frame_interval_s = 1.0;
  std::string rotations;  // "DEG,DEG,..."; empty: the unrotated view only
  bool back = false;      // the stitched back view too (GTRS's generator)
  bool scenes = false;    // also write each frame's scene file
  ViewArgs views;         // view size and degradation (rig perturbation not allowed)
  std::string metric = "navsim-v2-epdms";  // the labels' version: this or navsim-v1-pdms
  // Per frame, this many synthetic frames from perturbed starts, as stage 2
  // makes them (sim::FollowUpOptions), views with the suite's stage-2
  // degradation, labelled as stage-2 scenes are scored.
  int followups = 0;
  int limit = 0;
  bool progress = true;
  // "I/N": only the scenarios ShardOf assigns to shard I of N, for
  // `gtrs-bench merge` (MergeDatasetShards). Empty: all.
  std::string shard;
};

struct CollectStats {
  size_t frames = 0, scenarios_collected = 0, scenarios_resumed = 0, scenarios_skipped = 0;
  double label_s = 0.0, render_s = 0.0, wall_s = 0.0;  // scoring and rendering, summed over workers
  size_t candidates_labelled = 0;
};

// Joins the folders of a sharded collection (collect --shard I/N) into
// `out_dir`: every shard file copied (its size and SHA-256 checked against
// its manifest), scene files too, and dataset.json as the unsharded
// collection writes it. Refuses (core::InputError) a folder that is no
// dataset shard, shards of another collection, a missing or repeated
// shard, and an `out_dir` that holds a dataset already.
void MergeDatasetShards(const std::vector<std::string>& dirs, const std::string& out_dir,
                        std::ostream& out);

CollectStats RunCollect(const CollectArgs& args, const scenarios::Suite& suite,
                        const sim::WorldFactory& factory, std::ostream& out,
                        std::ostream& progress);

// Adds `gtrs-bench collect` and its flags to `app`; its runs use worlds from `factory`.
void AddCollectCommand(CLI::App& app, const sim::WorldFactory& factory);

}  // namespace gtrs::bench
