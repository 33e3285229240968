#pragma once

// Self-contained HTML pages of a run (`gtrs-bench report`) and of a
// comparison (`compare --html`): tables and inline SVG charts, no scripts,
// styles or images fetched from anywhere. Every number a reader checks
// carries a data-key attribute naming its field in the JSON output
// ("score.delta", "tags.left-turn.ci_low", ...), so that tests can hold
// the page to the JSON.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "bench/results/compare.h"
#include "bench/results/run_scores.h"

namespace gtrs::bench::results {

// Pictures of a flipped scene (PNG): its views and a BEV with both plans.
struct ScenePicture {
  std::string token;
  std::vector<uint8_t> views_png, bev_png;
};

std::string ComparisonHtml(const Comparison& c, const std::vector<ScenePicture>& pictures = {});

// A run alone: the version's table (stage 1, stage 2, combined), the
// score's scenario-bootstrap interval, per-tag scores, the per-scenario
// histogram and the weakest scenarios.
struct RunReport {
  std::string name;  // run id or folder
  std::string planner, suite;
  RunScores scores;
  ResampleOptions resample;
};
std::string RunHtml(const RunFolder& run, const RunReport& report);

// A sweep's page (`gtrs-bench sweep` writes it as DIR/report.html;
// `gtrs-bench report DIR` redraws it): its table from sweep.json with
// data-keys "results.<i>.<field>" and "corruptions.<p>.<family>.<field>",
// the charts (title, SVG) inline.
std::string SweepHtml(const nlohmann::json& sweep,
                      const std::vector<std::pair<std::string, std::string>>& charts);

// A standalone SVG line chart: one line per series over the x positions,
// with a shaded band where a series has low/high bounds (a sweep's curve).
struct ChartSeries {
  std::string name;
  std::vector<double> y, low, high;  // low/high empty: no band
};
std::string LineChartSvg(const std::string& title, const std::vector<std::string>& x_labels,
                         const std::vector<ChartSeries>& series);

}  // namespace gtrs::bench::results
