#pragma once

// Cached handover states (NAVSIM's cache-then-score): the SUMO state of a
// scenario at its handover, saved once and loaded by every evaluation of
// it. An entry is SUMO's state file followed by a trailer comment that
// holds its key and the SHA-256 of the state above it:
//
//   <!-- gtrs-handover-state/1
//   inputs <hex>    what the warm-up reads: the scenario's fields and the
//                   bytes of its network, demand and additional files
//   sumo <version>  libsumo's version string
//   backend <hex>   the SUMO backend's sources (sim/sumo/), at build time
//   sha256 <hex>    the state text before this comment
//   -->
//
// An entry whose key differs is stale, one whose trailer or digest does not
// check out is damaged; neither is ever loaded. No SUMO types here.

#include <string>

#include "scenarios/scenario.h"
#include "sim/sumo/sumo_world.h"

namespace gtrs::sim::internal {

struct HandoverKey {
  std::string inputs;   // InputsDigest
  std::string sumo;     // e.g. "SUMO 1.15.0"
  std::string backend;  // BackendRevision
};

// SHA-256 over the scenario's name, seed, t0 and ego and the contents of
// every file it names (not their folders: a suite may move). Throws
// core::InputError naming the file when one cannot be read.
std::string InputsDigest(const scenarios::Scenario& scenario);

// The backend's source digest, fixed when the project is configured.
const char* BackendRevision();

// The entry of `scenario_name` in the cache folder `dir`.
std::string CacheEntryPath(const std::string& dir, const std::string& scenario_name);

// The state text with its trailer.
std::string FormatCacheEntry(const std::string& state_xml, const HandoverKey& key);

// Reads and checks the entry at `path` against `key` (its `path` field is
// left to the caller); a valid entry's state, without the trailer, goes to
// `*state_xml`.
CachedStateCheck CheckCacheEntry(const std::string& path, const HandoverKey& key,
                                 std::string* state_xml);

}  // namespace gtrs::sim::internal
