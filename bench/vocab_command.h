#pragma once

// `gtrs-bench vocab --suite FILE --k K --seed S --out vocab.npy [--jobs N]
//  [--stride-s 0.5] [--iterations 30] [--threads 2] [--limit N]`: a GTRS
// trajectory vocabulary from a suite's drives. Every scenario runs with
// SUMO's drivers for the duration (t0 - 2 s to t0 + duration + 4 s); the
// 4-s futures of every vehicle (the ego and all traffic: all are driven by
// SUMO's driver model) start every stride along each drive, in the
// vehicle's own rear-axle frame; k-means++ (deterministic for the seed)
// clusters them into K centres, written as GTRS's (K, 40, 3) float32 .npy,
// with `<out>.json` beside it saying how it was made.

#include <iosfwd>
#include <string>

#include "bench/workers.h"
#include "scenarios/scenario.h"
#include "sim/evaluation.h"

namespace CLI {
class App;
}

namespace gtrs::bench {

struct VocabArgs {
  std::string suite_path;
  std::string out_path;
  int k = 8192;
  uint64_t seed = 0;
  int jobs = DefaultJobs();  // worker processes: the machine's cores
  int threads = 2;           // k-means threads (the result does not depend on it)
  double stride_s = 0.5;
  int iterations = 30;
  int limit = 0;
  bool progress = true;
};

// Returns the number of trajectories clustered.
size_t RunVocab(const VocabArgs& args, const scenarios::Suite& suite,
                const sim::WorldFactory& factory, std::ostream& out, std::ostream& progress);

// Adds `gtrs-bench vocab` and its flags to `app`; its runs use worlds from `factory`.
void AddVocabCommand(CLI::App& app, const sim::WorldFactory& factory);

}  // namespace gtrs::bench
