#pragma once

// History comfort (HC) and two-frame extended comfort (EC), as NAVSIM's
// pdm_comfort_metrics.py: Savitzky-Golay filtered signals, rounded to 8
// decimals, checked against bounds (HC) or compared between two plans (EC).

#include <cmath>
#include <vector>

#include "metrics/config.h"
#include "metrics/savgol.h"
#include "metrics/scene_context.h"
#include "metrics/tracker.h"

namespace gtrs::metrics {

// HC: the logged history (0.1 s samples) followed by the 41 tracked states,
// treated as uniformly spaced. With no history HC is 1.
double HistoryComfort(const std::vector<HistorySample>& history, const TrackedStates& states,
                      const EpdmsConfig& config);

// NAVSIM v1.1's comfort (PDMS's C): nuPlan's ego_is_comfortable on the 41
// tracked states alone, as v1.1's pdm_comfort_metrics computes it: rear-axle
// accelerations filtered over the whole 41-state window (jerks from an
// 8-sample filter, differentiated over 41; yaw over 5), the same bounds.
double TrackedComfortV1(const TrackedStates& states, const EpdmsConfig& config);

// EC between the current plan and the one `interval_s` earlier
// (0 < interval < 0.55 s): current states [0, 41 - o) against previous
// states [o, 41), o = round(interval / 0.1).
double ExtendedComfort(const TrackedStates& current, const TrackedStates& previous,
                       const EpdmsConfig& config, double interval_s = 0.5);

// The signal steps NAVSIM and nuPlan share (pdm_comfort_metrics.py,
// nuPlan's state_extractors): a Savitzky-Golay pass rounded to 8 decimals,
// the phase unwrap of headings, and the strict bounds check.
void FilterRounded(const SavgolFilter& f, const double* x, int n, double* out);
void PhaseUnwrap(const double* heading, int n, double* out);
bool AllWithin(const double* x, int n, double lo, double hi);

// Round half to even, as nearbyint in the default rounding mode, without
// the library call: adding and removing 2^52 leaves no fraction bits.
inline double RoundHalfEven(double v) {
  constexpr double kTwo52 = 4503599627370496.0;
  if (!(std::abs(v) < kTwo52)) return v;  // already integral, or not finite
  const double r = v >= 0.0 ? (v + kTwo52) - kTwo52 : (v - kTwo52) + kTwo52;
  return std::copysign(r, v);
}

// numpy.round(x, 8): scale, round half to even, unscale.
inline double Round8(double x) { return RoundHalfEven(x * 1e8) / 1e8; }

}  // namespace gtrs::metrics
