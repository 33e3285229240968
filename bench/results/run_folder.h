#pragma once

// The results folder of a `gtrs-bench run`: its files, the in-memory model
// of a run, writing it, and reading it back. A folder that was damaged
// (a file missing, cut short or edited by hand) is refused with an error
// that names the file, the line and the column; `compare`, `sweep` and the
// results store read runs through ReadRunFolder.
//
//   manifest.json  what ran: suite (name, version, hash), planner and its
//                  configuration, options, seeds, views, code revision
//   scenes.csv     one row per scored scene (two-stage) or plan (closed loop)
//   summary.json   the aggregate scores
//   timing.json    where the time went
//   plans.csv      each scored scene's plan (ego frame), for decision
//                  comparisons; folders from before it lack it

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/evaluation.h"

namespace gtrs::bench::results {

inline constexpr const char* kManifestFile = "manifest.json";
inline constexpr const char* kScenesFile = "scenes.csv";
inline constexpr const char* kSummaryFile = "summary.json";
inline constexpr const char* kTimingFile = "timing.json";
inline constexpr const char* kPlansFile = "plans.csv";

struct RunFolder {
  nlohmann::ordered_json manifest, summary, timing;
  std::vector<sim::SceneRow> scenes;   // in suite order
  std::vector<sim::PlanRecord> plans;  // one per scene token, in row order; empty: not recorded
};

// plans.csv: a header, then per plan its token, interval and the poses'
// x, y and heading in turn (as many as the plan has), numbers as scenes.csv.
std::string PlansCsv(const std::vector<sim::PlanRecord>& plans);
std::vector<sim::PlanRecord> ParsePlansCsv(const std::string& text, const std::string& where);

// scenes.csv: a header of the columns (token, scenario, stage, group,
// weight, every metric of metrics::kMetrics, planner_failure, failure),
// numbers in the shortest form that reads back to the same double, an
// absent EC empty, the failure quoted.
std::string ScenesCsv(const std::vector<sim::SceneRow>& rows);
// Throws core::InputError naming `where:LINE` and the column.
std::vector<sim::SceneRow> ParseScenesCsv(const std::string& text, const std::string& where);

// Writes the files (each atomically; JSON indented by one space; plans.csv
// when there are plans).
void WriteRunFolder(const std::string& dir, const RunFolder& run);
// Reads a folder written by WriteRunFolder. Refuses missing files, invalid
// JSON, a manifest without its suite, planner or options, bad rows, and a
// summary whose scene or plan count differs from scenes.csv.
RunFolder ReadRunFolder(const std::string& dir);

}  // namespace gtrs::bench::results
