#pragma once

// `gtrs-bench score SCENE.json [--prev PREV.json] [--threads N]
//  [--format json|csv] [--out FILE] [--no-human-filter] [--metric V[,V...]]`

#include <iosfwd>
#include <string>
#include <vector>

#include "metrics/epdms.h"

namespace CLI {
class App;
}

namespace gtrs::bench {

struct ScoreArgs {
  std::string scene_path;
  std::string prev_path;  // empty: no EC
  int threads = 1;
  std::string format = "json";
  std::string out_path;  // empty: standard output
  bool human_filter = true;
  std::string metric = "navsim-v2-epdms";  // comma-separated versions (metric_version.h)
};

// Reads, validates and scores; writes the result to out_path or `out`.
// Throws core::InputError for bad input, before anything is written.
void RunScore(const ScoreArgs& args, std::ostream& out);

// One version: {"token", "metric", "human_filter", "candidates": [{"index",
// the version's columns}]}; several: {"token", "versions": [that, ...]}.
std::string ScoresToJson(const metrics::SceneScores& scores,
                         metrics::MetricVersion version = metrics::MetricVersion::kEpdms);
std::string ScoresToJson(const std::vector<metrics::SceneScores>& scores,
                         const std::vector<metrics::MetricVersion>& versions);
// "index" and the version's columns.
std::string ScoresToCsv(const metrics::SceneScores& scores,
                        metrics::MetricVersion version = metrics::MetricVersion::kEpdms);

// Shortest text that reads back as the same double ("1", "0.93").
std::string FormatNumber(double v);

// Adds `gtrs-bench score` and its flags to `app`.
void AddScoreCommand(CLI::App& app);

}  // namespace gtrs::bench
