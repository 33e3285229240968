#include "metrics/metric_version.h"

#include <algorithm>

#include "core/error.h"

namespace gtrs::metrics {

namespace {

using R = MetricRole;

// EPDMS's columns: the metric table's, with its weights.
constexpr int kEpdmsColumns = kNumMetrics;
constexpr std::array<VersionColumn, kNumMetrics> EpdmsColumns() {
  constexpr EpdmsWeights w{};
  std::array<VersionColumn, kNumMetrics> out{};
  for (int i = 0; i < kNumMetrics; ++i) {
    const MetricInfo& m = kMetrics[static_cast<size_t>(i)];
    out[static_cast<size_t>(i)] = {m.metric, m.key, m.header, m.role, m.weight ? w.*m.weight : 0.0};
  }
  return out;
}

// PDMS (NAVSIM v1.1 PDMScorerConfig): C lives in the HC slot, DDC is
// reported with weight 0 (v1.1's driving_direction_weight).
constexpr std::array<VersionColumn, kNumMetrics> kPdmsColumns = {{
    {Metric::kNc, "nc", "NC", R::kMultiplicative, 0.0},
    {Metric::kDac, "dac", "DAC", R::kMultiplicative, 0.0},
    {Metric::kEp, "ep", "EP", R::kWeighted, 5.0},
    {Metric::kTtc, "ttc", "TTC", R::kWeighted, 5.0},
    {Metric::kHc, "c", "C", R::kWeighted, 2.0},
    {Metric::kDdc, "ddc", "DDC", R::kWeighted, 0.0},
    {Metric::kEpdms, "pdms", "PDMS", R::kScore, 0.0},
}};
constexpr int kPdmsNumColumns = 7;

}  // namespace

const std::array<MetricVersionInfo, kNumMetricVersions> kMetricVersions = {{
    {MetricVersion::kEpdms, "navsim-v2-epdms",
     "NAVSIM v2 main, after the human-filter fix (359c7f7)",
     "NAVSIM v2 / navhard two-stage papers from October 2025", HumanFilterRule::kRecomputed, true,
     true, kEpdmsColumns, EpdmsColumns()},
    {MetricVersion::kEpdmsPre151, "navsim-v2-epdms-pre151",
     "NAVSIM v2 before the human-filter fix (8021f91, v2.0 ... v2.2)",
     "NAVSIM v2 papers up to September 2025, and later ones comparing with them",
     HumanFilterRule::kColumnsOnly, true, true, kEpdmsColumns, EpdmsColumns()},
    {MetricVersion::kPdmsV1, "navsim-v1-pdms", "NAVSIM v1.1 (PDMScorer, pdm_score.py)",
     "NAVSIM v1 / navtest papers (PDMS), e.g. Transfuser, Hydra-MDP, DiffusionDrive",
     HumanFilterRule::kNone, false, false, kPdmsNumColumns, kPdmsColumns},
    {MetricVersion::kEpdmsOneStage, "navsim-v2-epdms-one-stage",
     "NAVSIM v2 main, run_pdm_score_one_stage.py", "NAVSIM v2 navtest-style one-stage EPDMS",
     HumanFilterRule::kRecomputed, false, true, kEpdmsColumns, EpdmsColumns()},
}};

const MetricVersionInfo& VersionInfo(MetricVersion v) {
  return kMetricVersions[static_cast<size_t>(v)];
}

bool AnyHumanFilter(const std::vector<MetricVersion>& versions) {
  return std::any_of(versions.begin(), versions.end(), [](MetricVersion v) {
    return VersionInfo(v).filter != HumanFilterRule::kNone;
  });
}

std::string MetricVersionNames() {
  std::string out;
  for (int i = 0; i < kNumMetricVersions; ++i) {
    if (i > 0) out += i + 1 == kNumMetricVersions ? " or " : ", ";
    out += kMetricVersions[static_cast<size_t>(i)].name;
  }
  return out;
}

MetricVersion ParseMetricVersion(const std::string& name, const std::string& where) {
  for (const MetricVersionInfo& info : kMetricVersions)
    if (name == info.name) return info.version;
  throw core::InputError(
      where, "unknown metric version '" + name + "' (known: " + MetricVersionNames() + ")");
}

std::vector<MetricVersion> ParseMetricVersions(const std::string& list, const std::string& where) {
  std::vector<MetricVersion> out;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    if (name.empty()) throw core::InputError(where, "empty metric version in '" + list + "'");
    const MetricVersion v = ParseMetricVersion(name, where);
    if (std::find(out.begin(), out.end(), v) != out.end())
      throw core::InputError(where, "metric version '" + name + "' given twice");
    out.push_back(v);
    start = comma + 1;
  }
  return out;
}

double CombineForVersion(const MetricScores& s, MetricVersion v) {
  const MetricVersionInfo& info = VersionInfo(v);
  double product = 1.0, weighted = 0.0, total = 0.0;
  for (int i = 0; i < info.num_columns; ++i) {
    const VersionColumn& c = info.columns[static_cast<size_t>(i)];
    const std::optional<double> value = Get(s, c.slot);
    if (c.role == MetricRole::kMultiplicative) {
      product *= *value;
    } else if (c.role == MetricRole::kWeighted && value && c.weight > 0.0) {
      weighted += c.weight * *value;
      total += c.weight;
    }
  }
  return product * (weighted / total);  // as NAVSIM v1.1 and compute_final_scores
}

}  // namespace gtrs::metrics
