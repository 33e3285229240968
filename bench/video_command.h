#pragma once

// `gtrs-bench video RUN --scenario NAME [--compare RUN2] [--out FILE.mp4]
//  [--db FILE]`: an MP4 of a closed-loop drive, replayed from the run's
// manifest (bench/replay.h): per plan (every 0.5 s, shown for 0.5 s) the
// planner's views and a BEV with its plan, captioned with the time and the
// plan's EPDMS; with --compare, a second run's drive of the same scenario
// beside it.

#include <string>

#include "sim/evaluation.h"

namespace CLI {
class App;
}

namespace gtrs::bench {

struct VideoArgs {
  std::string run, compare, scenario, out_path, db;
};

// Writes the video; returns its path.
std::string RunVideo(const VideoArgs& args, const sim::WorldFactory& factory);

void AddVideoCommand(CLI::App& app, const sim::WorldFactory& factory);

}  // namespace gtrs::bench
