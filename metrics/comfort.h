#pragma once

// History comfort (HC) and two-frame extended comfort (EC), as NAVSIM's
// pdm_comfort_metrics.py: Savitzky-Golay filtered signals, rounded to 8
// decimals, checked against bounds (HC) or compared between two plans (EC).

#include <vector>

#include "metrics/config.h"
#include "metrics/scene_context.h"
#include "metrics/tracker.h"

namespace gtrs::metrics {

// HC: the logged history (0.1 s samples) followed by the 41 tracked states,
// treated as uniformly spaced. With no history HC is 1.
double HistoryComfort(const std::vector<HistorySample>& history, const TrackedStates& states,
                      const EpdmsConfig& config);

// EC between the current plan and the one `interval_s` earlier
// (0 < interval < 0.55 s): current states [0, 41 - o) against previous
// states [o, 41), o = round(interval / 0.1).
double ExtendedComfort(const TrackedStates& current, const TrackedStates& previous,
                       const EpdmsConfig& config, double interval_s = 0.5);

// numpy.round(x, 8): scale, round half to even, unscale.
inline double Round8(double x) { return std::nearbyint(x * 1e8) / 1e8; }

}  // namespace gtrs::metrics
