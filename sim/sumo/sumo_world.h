#pragma once

// The SUMO backend of sim::World (libsumo, in process). libsumo holds one
// simulation per process and is not thread-safe: run scenarios in parallel
// with worker processes, never threads. This is the only code that includes
// libsumo headers.

#include <memory>

#include "scenarios/scenario.h"
#include "sim/world.h"

namespace gtrs::sim {

struct SumoOptions {
  bool quiet = true;  // no step log or warnings on the console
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

}  // namespace gtrs::sim
