#pragma once

// Cached handover states (NAVSIM's cache-then-score). Every simulator
// command starts each scenario's world from the simulator's saved state at
// the handover (2 s before t0): taken from the cache when it holds a valid
// entry, computed (and stored) otherwise. Results are the same either way,
// bit for bit. `gtrs-bench cache --suite FILE [--jobs N] [--limit N]
// [--check]` fills the cache ahead of time; `--cache-dir DIR` chooses it
// and `--no-cache` computes every state afresh and stores none.

#include <functional>
#include <iosfwd>
#include <string>

#include "bench/workers.h"
#include "scenarios/scenario.h"
#include "sim/evaluation.h"

namespace CLI {
class App;
}

namespace gtrs::bench {

// The cache flags of one command.
struct StateCacheSettings {
  std::string dir;  // the cache folder; DefaultStateCacheDir() unless --cache-dir
  bool use = true;  // false: --no-cache
};

// $GTRS_CACHE_DIR, else $XDG_CACHE_HOME/gtrs-bench, else
// $HOME/.cache/gtrs-bench, with "sumo-states" appended; empty without any of
// them (then nothing is cached).
std::string DefaultStateCacheDir();

// Adds --cache-dir and --no-cache to a simulator command; the folder is
// created when the command line is parsed (a folder that cannot be made is
// bad input, reported before any work).
void AddStateCacheFlags(CLI::App& cmd, StateCacheSettings* settings);

// What a backend's cache holds for a scenario, t0 at the handover
// (sim::HandoverScenario), in the cache folder given.
using CachedStateChecker = std::function<sim::CachedStateCheck(const scenarios::Scenario& handover,
                                                               const std::string& dir)>;

struct CacheArgs {
  std::string suite_path;
  int jobs = DefaultJobs();
  int limit = 0;
  bool check_only = false;  // --check: report, compute nothing
  bool progress = true;
};

// Fills the cache for the suite's scenarios (worlds from `factory`, which
// must store their states in `cache_dir`) and reports each scenario on
// `out`. Returns the number of scenarios that failed (bad input or the
// simulator failing).
int RunCache(const CacheArgs& args, const scenarios::Suite& suite, const std::string& cache_dir,
             const sim::WorldFactory& factory, const CachedStateChecker& check, std::ostream& out,
             std::ostream& progress);

// Adds `gtrs-bench cache` to `app`. `settings` is the cache the factory's
// worlds use (its flags are added here too); a failed scenario makes the
// command exit with status 2.
void AddCacheCommand(CLI::App& app, const sim::WorldFactory& factory,
                     const CachedStateChecker& check, StateCacheSettings* settings);

}  // namespace gtrs::bench
