#include "metrics/comfort.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/error.h"
#include "metrics/savgol.h"

namespace gtrs::metrics {

namespace {

// NAVSIM computes delta as the mean spacing of arange(n) * 0.1, i.e. 0.1.
constexpr double kDelta = kDt;

struct Filters {
  SavgolFilter accel{8, 2};             // min(8, n), order 2
  SavgolFilter jerk{15, 2, 1, kDelta};  // min(15, n), order 2, first derivative
  SavgolFilter yaw_rate{5, 2, 1, kDelta};
  SavgolFilter yaw_accel_hc{5, 3, 2, kDelta};  // HC: order 3
  SavgolFilter yaw_accel_ec{5, 2, 2, kDelta};  // EC: order 2
};
const Filters& GetFilters() {
  static const Filters filters;
  return filters;
}

}  // namespace

// _phase_unwrap: subtract 2 pi times the running count of rounded jumps.
void PhaseUnwrap(const double* h, int n, double* out) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double adjust = 0.0;
  out[0] = h[0];
  for (int i = 1; i < n; ++i) {
    adjust += std::nearbyint((h[i] - h[i - 1]) / kTwoPi);
    out[i] = h[i] - kTwoPi * adjust;
  }
}

void FilterRounded(const SavgolFilter& f, const double* x, int n, double* out) {
  f.Apply(x, n, out);
  for (int i = 0; i < n; ++i) out[i] = Round8(out[i]);
}

bool AllWithin(const double* x, int n, double lo, double hi) {
  for (int i = 0; i < n; ++i)
    if (!(x[i] > lo && x[i] < hi)) return false;
  return true;
}

double HistoryComfort(const std::vector<HistorySample>& history, const TrackedStates& s,
                      const EpdmsConfig& c) {
  if (history.empty()) return 1.0;
  const int h = static_cast<int>(history.size());
  const int n = h + kNumStates;
  // Per-thread buffers: any history length, no allocation once warm.
  thread_local std::vector<double> buffer;
  buffer.resize(static_cast<size_t>(n) * 7);
  double* lon = buffer.data();
  double* lat = lon + n;
  double* mag = lat + n;
  double* heading = mag + n;
  double* a = heading + n;
  double* b = a + n;
  double* unwrapped = b + n;
  // Pacifica: centre 1.461 m ahead of the rear axle (NAVSIM's default vehicle).
  const double d = core::VehicleParams{}.rear_axle_to_center();
  for (int i = 0; i < h; ++i) {
    // Logged states carry no yaw rate or yaw acceleration (NAVSIM's are 0).
    lon[i] = history[i].ax;
    lat[i] = history[i].ay;
    mag[i] = std::hypot(history[i].ax, history[i].ay);
    heading[i] = history[i].heading;
  }
  for (int k = 0; k < kNumStates; ++k) {
    const int i = h + k;
    // Centre-frame acceleration as NAVSIM's get_acceleration_shifted writes
    // it: a_rear + d * (w^2 + alpha) on the x component.
    lon[i] = s.ax[k] + d * (s.yaw_rate[k] * s.yaw_rate[k] + s.yaw_acc[k]);
    lat[i] = s.ay[k];
    mag[i] = std::hypot(s.ax[k], s.ay[k]);
    heading[i] = s.heading[k];
  }
  const Filters& f = GetFilters();
  FilterRounded(f.accel, lon, n, a);
  if (!AllWithin(a, n, c.hc_min_lon_accel, c.hc_max_lon_accel)) return 0.0;
  FilterRounded(f.jerk, a, n, b);
  if (!AllWithin(b, n, -c.hc_max_abs_lon_jerk, c.hc_max_abs_lon_jerk)) return 0.0;
  FilterRounded(f.accel, lat, n, a);
  if (!AllWithin(a, n, -c.hc_max_abs_lat_accel, c.hc_max_abs_lat_accel)) return 0.0;
  FilterRounded(f.accel, mag, n, a);
  FilterRounded(f.jerk, a, n, b);
  if (!AllWithin(b, n, -c.hc_max_abs_jerk, c.hc_max_abs_jerk)) return 0.0;
  PhaseUnwrap(heading, n, unwrapped);
  FilterRounded(f.yaw_rate, unwrapped, n, a);
  if (!AllWithin(a, n, -c.hc_max_abs_yaw_rate, c.hc_max_abs_yaw_rate)) return 0.0;
  FilterRounded(f.yaw_accel_hc, unwrapped, n, a);
  if (!AllWithin(a, n, -c.hc_max_abs_yaw_accel, c.hc_max_abs_yaw_accel)) return 0.0;
  return 1.0;
}

double TrackedComfortV1(const TrackedStates& s, const EpdmsConfig& c) {
  constexpr int n = kNumStates;
  // v1.1 passes window_length = n_time to the acceleration and jerk filters
  // (the jerk's acceleration keeps the default 8); the yaw filters ignore it.
  static const SavgolFilter accel_all(n, 2);
  static const SavgolFilter jerk_all(n, 2, 1, kDelta);
  const Filters& f = GetFilters();
  double lon[n], lat[n], mag[n], a[n], b[n], unwrapped[n];
  for (int i = 0; i < n; ++i) {
    lon[i] = s.ax[i];
    lat[i] = s.ay[i];
    mag[i] = std::hypot(s.ax[i], s.ay[i]);
  }
  FilterRounded(accel_all, lon, n, a);
  if (!AllWithin(a, n, c.hc_min_lon_accel, c.hc_max_lon_accel)) return 0.0;
  FilterRounded(accel_all, lat, n, a);
  if (!AllWithin(a, n, -c.hc_max_abs_lat_accel, c.hc_max_abs_lat_accel)) return 0.0;
  FilterRounded(f.accel, mag, n, a);
  FilterRounded(jerk_all, a, n, b);
  if (!AllWithin(b, n, -c.hc_max_abs_jerk, c.hc_max_abs_jerk)) return 0.0;
  FilterRounded(f.accel, lon, n, a);
  FilterRounded(jerk_all, a, n, b);
  if (!AllWithin(b, n, -c.hc_max_abs_lon_jerk, c.hc_max_abs_lon_jerk)) return 0.0;
  PhaseUnwrap(s.heading.data(), n, unwrapped);
  FilterRounded(f.yaw_accel_hc, unwrapped, n, a);
  if (!AllWithin(a, n, -c.hc_max_abs_yaw_accel, c.hc_max_abs_yaw_accel)) return 0.0;
  FilterRounded(f.yaw_rate, unwrapped, n, a);
  if (!AllWithin(a, n, -c.hc_max_abs_yaw_rate, c.hc_max_abs_yaw_rate)) return 0.0;
  return 1.0;
}

namespace {

struct EcFeatures {
  double accel[kNumStates], jerk[kNumStates], yaw_rate[kNumStates], yaw_accel[kNumStates];
};

void ExtractEcFeatures(const TrackedStates& s, int first, int n, EcFeatures* out) {
  const Filters& f = GetFilters();
  double mag[kNumStates], heading[kNumStates], unwrapped[kNumStates];
  for (int i = 0; i < n; ++i) {
    mag[i] = std::hypot(s.ax[first + i], s.ay[first + i]);
    heading[i] = s.heading[first + i];
  }
  FilterRounded(f.accel, mag, n, out->accel);
  FilterRounded(f.jerk, out->accel, n, out->jerk);
  PhaseUnwrap(heading, n, unwrapped);
  FilterRounded(f.yaw_rate, unwrapped, n, out->yaw_rate);
  FilterRounded(f.yaw_accel_ec, unwrapped, n, out->yaw_accel);
}

double RmsDifference(const double* a, const double* b, int n) {
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = a[i] - b[i];
    sum += d * d;
  }
  return std::sqrt(sum / n);
}

}  // namespace

double ExtendedComfort(const TrackedStates& current, const TrackedStates& previous,
                       const EpdmsConfig& c, double interval_s) {
  if (!(interval_s > 0.0 && interval_s < 0.55))
    throw core::ProgrammerError("EC needs frames 0 < dt < 0.55 s apart, got " +
                                std::to_string(interval_s));
  // Python's round: half to even.
  const int o = static_cast<int>(std::nearbyint(interval_s / kDt));
  if (o < 1) throw core::ProgrammerError("EC frames overlap by less than one step");
  const int n = kNumStates - o;
  EcFeatures cur, prev;
  ExtractEcFeatures(current, 0, n, &cur);
  ExtractEcFeatures(previous, o, n, &prev);
  const bool ok = RmsDifference(cur.accel, prev.accel, n) <= c.ec_accel &&
                  RmsDifference(cur.jerk, prev.jerk, n) <= c.ec_jerk &&
                  RmsDifference(cur.yaw_rate, prev.yaw_rate, n) <= c.ec_yaw_rate &&
                  RmsDifference(cur.yaw_accel, prev.yaw_accel, n) <= c.ec_yaw_accel;
  return ok ? 1.0 : 0.0;
}

}  // namespace gtrs::metrics
