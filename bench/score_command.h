#pragma once

// `gtrs-bench score SCENE.json [--prev PREV.json] [--threads N]
//  [--format json|csv] [--out FILE] [--no-human-filter]`

#include <iosfwd>
#include <string>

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
};

// Reads, validates and scores; writes the result to out_path or `out`.
// Throws core::InputError for bad input, before anything is written.
void RunScore(const ScoreArgs& args, std::ostream& out);

std::string ScoresToJson(const metrics::SceneScores& scores);
std::string ScoresToCsv(const metrics::SceneScores& scores);

// Shortest text that reads back as the same double ("1", "0.93").
std::string FormatNumber(double v);

// Adds `gtrs-bench score` and its flags to `app`.
void AddScoreCommand(CLI::App& app);

}  // namespace gtrs::bench
