#pragma once

// A run's suite score rebuilt from its scene rows, one metric version at a
// time, and split by scenario so that `compare` can resample scenarios.
//
// Every suite score is a mean of rows: two-stage EPDMS is the mean of the
// groups' combined rows (and stage 1 / stage 2 the means of their rows),
// one-stage the mean of the stage-1 scenes, closed loop the mean over
// plans. So each scenario is kept as the sums of its rows and how many
// there are, per section, and any set of scenarios (with repeats) scores as
// sum / count.

#include <array>
#include <string>
#include <vector>

#include "bench/results/run_folder.h"
#include "metrics/metric_version.h"
#include "metrics/two_stage.h"

namespace gtrs::bench::results {

enum class Section { kStageOne, kStageTwo, kCombined };
inline constexpr int kNumSections = 3;
// "stage_one", "stage_two", "combined"; closed loop has stage_one only,
// read as "per plan".
const char* SectionKey(Section s);
// "stage 1", "stage 2", "combined"; "per plan" in closed loop (`mode`).
const char* SectionTitle(Section s, const std::string& mode);

struct ScenarioScores {
  std::string scenario;
  std::vector<std::string> tags;  // the suite's, as the manifest records them
  std::array<metrics::MetricRow, kNumSections> sum{};
  std::array<double, kNumSections> count{};
};

struct RunScores {
  std::string mode;  // "two-stage" or "closed-loop"
  metrics::MetricVersion version = metrics::MetricVersion::kEpdms;
  bool two_stage = false;                 // stage 2 and combined are scored
  std::vector<ScenarioScores> scenarios;  // evaluated scenarios, in run order
  // The run's aggregate as `run` computes it (metrics::AggregateTwoStage,
  // AggregateStageOne, the mean over plans); sections not scored are 0.
  std::array<metrics::MetricRow, kNumSections> aggregate{};
  double score = 0.0;  // the version's final score
  Section final_section = Section::kStageOne;
};

// The metric versions a run's rows hold, in the order of its first scenario.
std::vector<metrics::MetricVersion> RowVersions(const RunFolder& run);

// Throws core::InputError (naming `where`) when the run has no rows of
// `version`, a group is malformed, or the rebuilt score differs from the
// one its summary.json records.
RunScores ScoreRun(const RunFolder& run, metrics::MetricVersion version, const std::string& where);

// The mean of `section` over the scenarios at `indices` (repeats count).
metrics::MetricRow SectionMean(const std::vector<ScenarioScores>& scenarios,
                               const std::vector<int>& indices, Section section);

}  // namespace gtrs::bench::results
