#pragma once

// `gtrs-bench compare BASE NEW`: is NEW better than BASE, where, and is the
// difference real? Two runs of the same suite, metric version and
// evaluation options are paired by scenario and scene token; the score
// delta gets a scenario-bootstrap CI and a sign-flip p-value
// (paired_stats.h), every sub-metric and section its delta, each suite tag
// its own CI, and the scenes whose multiplicative sub-metrics flipped are
// listed by their weight in the score; where both runs kept their plans,
// how many stage-1 plans changed (decision consistency).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bench/results/paired_stats.h"
#include "bench/results/run_folder.h"
#include "bench/results/run_scores.h"

namespace gtrs::bench::results {

struct CompareOptions {
  ResampleOptions resample;
  std::optional<metrics::MetricVersion> metric;  // default: BASE's first version
  bool allow_option_diff = false;                // else differing options are refused
  int top = 10;                                  // regressions and improvements listed
};

// A run to compare and what to call it in messages (a run id or a folder).
struct NamedRun {
  std::string name;
  RunFolder run;
};

struct MetricDelta {
  Section section;
  std::string key, header;  // the version's column
  PairedDelta delta;
};

struct TagDelta {
  std::string tag;
  int scenarios = 0;
  PairedDelta delta;
};

// A scene where a multiplicative sub-metric passed in one run and failed
// in the other.
struct SceneFlip {
  std::string token, scenario;
  int stage = 1;
  double weight = 1.0;  // its weight in the score: 1 in stage 1, the endpoint weight in stage 2
  std::vector<std::string> metrics;  // the flipped columns, "dac" ...
  bool regression = false;           // NEW fails where BASE passed (in the first flipped column)
  metrics::MetricScores base, next;  // both runs' sub-scores
};

// How the stage-1 plans of two runs differ, scene by scene: a plan changed
// when any pose moved by more than 1 um or the pose count differs (for a
// vocabulary planner, another pick); the mean pose and endpoint distances.
struct PlanChanges {
  int scenes = 0, changed = 0;
  double mean_displacement_m = 0.0, mean_endpoint_displacement_m = 0.0;
  double rate() const { return scenes ? static_cast<double>(changed) / scenes : 0.0; }
};

// Empty when either run has no plans.csv or no stage-1 scene is in both.
std::optional<PlanChanges> StageOnePlanChanges(const RunFolder& base, const RunFolder& next);

struct ScenarioDelta {
  std::string scenario;
  double base = 0.0, next = 0.0, delta = 0.0;  // the scenario's own score
};

struct Comparison {
  std::string base_name, new_name;
  std::string base_planner, new_planner;
  metrics::MetricVersion version = metrics::MetricVersion::kEpdms;
  std::string mode;
  ResampleOptions resample;
  std::vector<std::string> option_differences;  // only with allow_option_diff
  std::vector<std::string> excluded;            // scenarios only one run evaluated, and why
  int scenarios = 0, paired_scenes = 0;
  PairedDelta score;
  std::string verdict;  // "better", "worse" or "no difference detected"
  std::vector<MetricDelta> metrics;
  std::vector<TagDelta> tags;
  std::vector<SceneFlip> flips;
  std::optional<PlanChanges> plans;         // stage-1 plans changed; empty without plans
  std::vector<ScenarioDelta> per_scenario;  // run order
  std::vector<ScenarioDelta> regressions, improvements;  // the top ones by delta
};

// What differs between the two runs' suite and evaluation settings, one
// line each ("options.traffic: 'reactive' in BASE, 'log-replay' in NEW");
// empty when they may be compared. The metric version is checked apart.
std::vector<std::string> SettingDifferences(const NamedRun& base, const NamedRun& next);

// Throws core::InputError naming what differs (or what is damaged).
Comparison CompareRuns(const NamedRun& base, const NamedRun& next, const CompareOptions& options);

std::string ComparisonText(const Comparison& c);
std::string ComparisonMarkdown(const Comparison& c);
nlohmann::ordered_json ComparisonJson(const Comparison& c);

}  // namespace gtrs::bench::results
