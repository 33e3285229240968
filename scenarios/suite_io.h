#pragma once

// Reading `gtrs-suite/1` files (scenarios/README.md documents the format).
// LoadSuite checks everything it can without running SUMO and reports every
// problem at once in one core::InputError:
//   suite.json: 2 problems:
//     scenarios[3](grid-left).ego.route[2]: unknown edge 'x' in grid.net.xml
//     scenarios[5](bo-07).t0_s: 10 is before ego depart_s 9 + 1.5 s of history
// Paths in the returned suite are absolute; compact `repeat` entries are
// expanded; an ego taken from the demand gets its depart_s from there.

#include <string>

#include "scenarios/scenario.h"

namespace gtrs::scenarios {

inline constexpr char kSuiteFormat[] = "gtrs-suite/1";

// Time the ego must be driving before t0: the runners take over the world at
// t0 - 2 s (1.5 s of history before the previous frame at t0 - 0.5 s).
inline constexpr double kMinHistoryS = 2.0;

// Reads, expands and validates the suite at `path` and computes its hash.
// Throws core::InputError(path, "N problems:\n  ...") on bad input.
Suite LoadSuite(const std::string& path);

// The suite as resolved: every scenario written out with every field
// (absolute paths, no defaults, no repeat), in `gtrs-suite/1`. Loading the
// text again gives the same scenarios. For run manifests.
std::string SuiteToJson(const Suite& suite);

}  // namespace gtrs::scenarios
