#pragma once

// The commands on recorded runs (bench/results/):
//   gtrs-bench compare BASE NEW [--db FILE] [--metric V] [--resamples N]
//     [--seed S] [--allow-option-diff] [--fail-if-worse DELTA]
//     [--format text|json|markdown] [--out FILE] [--top N] [--html DIR]
//   gtrs-bench report RUN [--db FILE] [--metric V] [--out FILE.html]
//   gtrs-bench runs [--db FILE] [--suite NAME] [--planner NAME] [--limit N]
//   gtrs-bench import DIR... [--db FILE]
// BASE and NEW are each a results folder or a run id (or a unique prefix
// of one) in the store.

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "bench/results/compare.h"
#include "bench/results/report_html.h"

namespace CLI {
class App;
}

namespace gtrs::bench {

struct CompareArgs {
  std::string base, next;
  std::string db;
  std::string metric;  // empty: BASE's first version
  results::ResampleOptions resample;
  bool allow_option_diff = false;
  std::optional<double> fail_if_worse;  // exit 1 when the CI's upper bound < -DELTA
  std::string format = "text";
  std::string out_path;  // empty: standard output
  int top = 10;
  std::string html_dir;  // also DIR/index.html (report_html.h)
  int pictures = 4;  // with html_dir: the top flipped scenes drawn, each run's scenario replayed
};

struct ReportArgs {
  std::string run;
  std::string db;
  std::string metric;    // empty: the run's first version
  std::string out_path;  // default: RUN/report.html for a folder, results/report-ID.html for an id
  results::ResampleOptions resample;
};

// Writes the run's HTML page; returns its path.
std::string RunReport(const ReportArgs& args);

// A results folder, or a run of the store at `db` by id or prefix.
results::NamedRun OpenRun(const std::string& what, const std::string& db);

// Draws the top `count` flipped scenes of a comparison for its HTML page
// (bench/compare_pictures.h replays them); empty: a page without pictures.
using FlipPictureMaker = std::function<std::vector<results::ScenePicture>(
    const results::Comparison&, const results::NamedRun& base, const results::NamedRun& next,
    int count)>;

// Writes the comparison; returns the exit status (1: --fail-if-worse
// tripped).
int RunCompare(const CompareArgs& args, std::ostream& out, const FlipPictureMaker& draw);

// Adds compare, report, runs and import; `exit_status` receives compare's status.
void AddResultsCommands(CLI::App& app, const FlipPictureMaker& draw, int* exit_status);

}  // namespace gtrs::bench
