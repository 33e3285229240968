#pragma once

// The scores papers report, each a named version (docs/epdms.md, "Metric
// versions"): which columns it has, which multiply and which are weighted
// and by how much, what its human filter does, and whether it aggregates in
// two stages. Scoring (metrics/epdms.h) and every output take a version;
// results record its name.
//
// - navsim-v2-epdms: NAVSIM v2's EPDMS at main (0a380a9), the human filter
//   after its fix (navsim issue #151, 359c7f7): the zeroed sub-scores the
//   human also fails are lifted to 1 and the score is recomputed.
// - navsim-v2-epdms-pre151: the same before the fix: the sub-score columns
//   are lifted, but multiplicative_metrics_prod and weighted_metrics are not
//   recomputed, so the score is the unfiltered one.
// - navsim-v1-pdms: NAVSIM v1.1's PDMS, NC x DAC x (5 EP + 5 TTC + 2 C) / 12:
//   C is nuPlan's comfort of the 41 tracked states (v1.1 pdm_comfort_metrics,
//   rear-axle accelerations), EP masks progress by NC x DAC, TTC looks from
//   every state, DDC is reported with weight 0 and counts junctions; no human
//   filter, no EC, one stage.
// - navsim-v2-epdms-one-stage: navsim-v2-epdms per scene, averaged over the
//   stage-1 (original) scenes only, without the two-stage weighting
//   (run_pdm_score_one_stage.py).

#include <array>
#include <string>
#include <vector>

#include "metrics/metric_table.h"

namespace gtrs::metrics {

enum class MetricVersion { kEpdms, kEpdmsPre151, kPdmsV1, kEpdmsOneStage };

enum class HumanFilterRule {
  kNone,         // no filter
  kRecomputed,   // lifted sub-scores, score recomputed (after navsim #151)
  kColumnsOnly,  // lifted sub-scores, score left as it was (before #151)
};

// One output column of a version: the MetricScores slot it is kept in, its
// name in files and tables, and its part in the score.
struct VersionColumn {
  Metric slot;
  const char* key;
  const char* header;
  MetricRole role;
  double weight;  // weighted columns; 0 for a column reported but not scored
};

struct MetricVersionInfo {
  MetricVersion version;
  const char* name;    // --metric value, recorded in results
  const char* navsim;  // the NAVSIM code it follows
  const char* era;     // which papers report it
  HumanFilterRule filter;
  bool two_stage;         // two-stage aggregation (stage-2 scenes count)
  bool extended_comfort;  // EC from the previous frame
  int num_columns;
  std::array<VersionColumn, kNumMetrics> columns;
};

inline constexpr int kNumMetricVersions = 4;
extern const std::array<MetricVersionInfo, kNumMetricVersions> kMetricVersions;

const MetricVersionInfo& VersionInfo(MetricVersion v);
// The version named `name`; an unknown name is an input error at `where`
// listing the known ones.
MetricVersion ParseMetricVersion(const std::string& name, const std::string& where);
// "a,b,...": at least one, no repeats, in the order given.
std::vector<MetricVersion> ParseMetricVersions(const std::string& list, const std::string& where);
// Whether any of `versions` has a human filter (then an original scene
// needs its human trajectory).
bool AnyHumanFilter(const std::vector<MetricVersion>& versions);
// Every version's name, in table order ("a, b, c or d" for messages).
std::string MetricVersionNames();

// The version's score from the sub-scores in `s` (its columns only; EC
// counts when present and the version has it).
double CombineForVersion(const MetricScores& s, MetricVersion v);

}  // namespace gtrs::metrics
