#pragma once

// The SUMO backend of sim::World (libsumo, in process). libsumo holds one
// simulation per process and is not thread-safe: run scenarios in parallel
// with worker processes, never threads. This is the only code that includes
// libsumo headers.

#include <memory>
#include <string>

#include "scenarios/scenario.h"
#include "sim/world.h"

namespace gtrs::sim {

struct SumoOptions {
  bool quiet = true;  // no step log or warnings on the console
  // How the world reaches the scenario's t0:
  // - kDirect: SUMO steps from time 0 to t0 in this world;
  // - kFromState: SUMO's state at t0 is saved and the world starts from
  //   that state, whether it was just computed or taken from `cache_dir`,
  //   so that a cached and an uncached evaluation are the same, bit for bit.
  enum class Start { kDirect, kFromState };
  Start start = Start::kDirect;
  // kFromState: the folder of cached handover states (sim/sumo/state_cache.h);
  // a missing, stale or damaged entry is computed and written there. Empty:
  // the state is computed for this world alone (`run --no-cache`).
  std::string cache_dir;
};

// Starts SUMO for `scenario` (its network, demand, additional files and
// seed, step length 0.1 s), inserts the ego when the scenario defines one,
// and runs with SUMO's driver in charge of the ego until the scenario's t0.
// Throws core::InputError naming the scenario and field for bad scenarios
// (unknown ego vehicle or edges, an ego that cannot be inserted or has not
// departed by t0) and SimulatorError when SUMO itself fails. Closing the
// returned world closes SUMO; only one may be open per process.
std::unique_ptr<World> OpenSumoWorld(const scenarios::Scenario& scenario,
                                     const SumoOptions& options = {});

// What the cache folder holds for `scenario` (t0 as OpenSumoWorld takes it):
// the entry's path and whether it is missing, usable, stale or damaged (and
// why). Reads the scenario's files; throws core::InputError when one cannot
// be read. Needs no SUMO world.
CachedStateCheck CheckCachedState(const scenarios::Scenario& scenario,
                                  const std::string& cache_dir);

}  // namespace gtrs::sim
