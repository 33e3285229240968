#pragma once

// Reading `gtrs-suite/1` files (scenarios/README.md documents the format).
// LoadSuite checks everything it can without running SUMO and reports every
// problem at once in one core::InputError:
//   suite.json: 2 problems:
//     scenarios[3](grid-left).ego.route[2]: unknown edge 'x' in grid.net.xml
//     scenarios[5](bo-07).t0_s: 10.0 is before ego depart_s 9.0 + 1.5 s
// Paths in the returned suite are absolute; compact `repeat` entries are
// expanded; an ego taken from the demand gets its depart_s from there.

#include <string>

#include "scenarios/scenario.h"

namespace gtrs::scenarios {

inline constexpr char kSuiteFormat[] = "gtrs-suite/1";

// History the harness needs before t0: t0_s >= ego.depart_s + this.
inline constexpr double kMinHistoryS = 1.5;

// Reads, expands and validates the suite at `path` and computes its hash.
// Throws core::InputError(path, "N problems:\n  ...") on bad input.
Suite LoadSuite(const std::string& path);

// The suite as resolved: every scenario written out with every field
// (absolute paths, no defaults, no repeat), in `gtrs-suite/1`. Loading the
// text again gives the same scenarios. For run manifests.
std::string SuiteToJson(const Suite& suite);

}  // namespace gtrs::scenarios
