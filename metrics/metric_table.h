#pragma once

// The metric set as data: one row per column of the extended PDM score, in
// the order every output uses (scenes.csv, JSON, printed tables, dataset
// labels). CSV, JSON, tables, labels and loss weights loop over kMetrics,
// so a new column is one row here plus its field in MetricScores. The model
// is NAVSIM's MultiMetricIndex / WeightedMetricIndex (pdm_scorer.py).

#include <array>
#include <optional>
#include <string>

#include "core/error.h"
#include "metrics/config.h"

namespace gtrs::metrics {

// One candidate's scores.
struct MetricScores {
  double nc = 1.0, dac = 1.0, ddc = 1.0, tlc = 1.0;
  double ep = 1.0, ttc = 1.0, lk = 1.0, hc = 1.0;
  std::optional<double> ec;  // absent without a previous frame
  double epdms = 0.0;

  double Multiplicative() const { return nc * dac * ddc * tlc; }
};

enum class Metric { kNc, kDac, kDdc, kTlc, kEp, kTtc, kLk, kHc, kEc, kEpdms };

enum class MetricRole {
  kMultiplicative,  // multiplies the score
  kWeighted,        // enters the weighted average
  kScore,           // the score itself
};

struct MetricInfo {
  Metric metric;
  const char* key;     // CSV column, JSON key
  const char* header;  // printed-table column
  MetricRole role;
  double MetricScores::*field;   // nullptr for EC (optional)
  double EpdmsWeights::*weight;  // the weighted ones' weight, else nullptr
  bool human_filtered;           // the human filter may reset it to 1
};

inline constexpr int kNumMetrics = 10;
inline constexpr std::array<MetricInfo, kNumMetrics> kMetrics = {{
    {Metric::kNc, "nc", "NC", MetricRole::kMultiplicative, &MetricScores::nc, nullptr, true},
    {Metric::kDac, "dac", "DAC", MetricRole::kMultiplicative, &MetricScores::dac, nullptr, true},
    {Metric::kDdc, "ddc", "DDC", MetricRole::kMultiplicative, &MetricScores::ddc, nullptr, true},
    {Metric::kTlc, "tlc", "TLC", MetricRole::kMultiplicative, &MetricScores::tlc, nullptr, true},
    {Metric::kEp, "ep", "EP", MetricRole::kWeighted, &MetricScores::ep, &EpdmsWeights::ep, true},
    {Metric::kTtc, "ttc", "TTC", MetricRole::kWeighted, &MetricScores::ttc, &EpdmsWeights::ttc,
     true},
    {Metric::kLk, "lk", "LK", MetricRole::kWeighted, &MetricScores::lk, &EpdmsWeights::lk, true},
    {Metric::kHc, "hc", "HC", MetricRole::kWeighted, &MetricScores::hc, &EpdmsWeights::hc, true},
    {Metric::kEc, "ec", "EC", MetricRole::kWeighted, nullptr, &EpdmsWeights::ec, false},
    {Metric::kEpdms, "epdms", "EPDMS", MetricRole::kScore, &MetricScores::epdms, nullptr, false},
}};

constexpr int Index(Metric m) { return static_cast<int>(m); }
constexpr const MetricInfo& Info(Metric m) { return kMetrics[static_cast<size_t>(Index(m))]; }

constexpr bool TableInEnumOrder() {
  for (int i = 0; i < kNumMetrics; ++i)
    if (Index(kMetrics[static_cast<size_t>(i)].metric) != i) return false;
  return true;
}
static_assert(TableInEnumOrder(), "kMetrics rows follow enum Metric");

// The value of `m` in `s`; empty for an absent EC.
inline std::optional<double> Get(const MetricScores& s, Metric m) {
  const MetricInfo& info = Info(m);
  if (!info.field) return s.ec;
  return s.*info.field;
}

// Sets `m` in `s`; an empty value is allowed for EC only (an absent EC).
inline void Set(MetricScores& s, Metric m, std::optional<double> v) {
  const MetricInfo& info = Info(m);
  if (!info.field) {
    s.ec = v;
    return;
  }
  core::Check(v.has_value(), std::string(info.key) + " cannot be absent (only EC can)");
  s.*info.field = *v;
}

}  // namespace gtrs::metrics
