#pragma once

// `mpirun -n K gtrs-bench run --mpi ...`: the suite's scenarios spread over
// K MPI ranks by the shard hash (rank r runs shard r of K, with its own
// worker processes, into a folder of its own under the temporary
// directory); rank 0 gathers every rank's shard record over MPI (no shared
// file system needed) and writes the run folder as `gtrs-bench merge`
// does, so scenes.csv, plans.csv and summary.json are byte-identical to a
// single-process run. The only code that includes mpi.h.

#include <iosfwd>

#include "bench/run_command.h"
#include "scenarios/scenario.h"
#include "sim/world.h"

namespace gtrs::bench {

// Initialises and finalises MPI itself. Every rank returns normally or
// every rank throws: core::InputError for bad arguments (--shard given,
// no --out), std::runtime_error naming the ranks that failed otherwise.
void RunSuiteOverMpi(const RunArgs& args, const scenarios::Suite& suite,
                     const sim::WorldFactory& factory, std::ostream& out, std::ostream& progress);

}  // namespace gtrs::bench
