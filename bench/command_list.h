#pragma once

// Every gtrs-bench command with its one-line description, in one list: the
// light gtrs-bench (bench/main.cc) lists them all in its help and runs the
// light ones itself; each command file takes its description from here.

#include <string>
#include <string_view>

#include "core/error.h"

namespace gtrs::bench {

struct CommandInfo {
  const char* name;
  const char* description;
  // Runs in the light gtrs-bench: needs neither the simulator, the renderer
  // nor libtorch (compare with --html draws replayed scenes: not light).
  bool light;
};

inline constexpr CommandInfo kCommands[] = {
    {"score", "Score a scene's candidate trajectories with EPDMS", true},
    {"run", "Run a planner on a scenario suite with SUMO traffic", false},
    {"merge", "Join the shard folders of a run (run --shard I/N) into the whole run's results",
     false},
    {"cache", "Compute and store each scenario's simulator state at its handover, ahead of runs",
     false},
    {"export-scenes", "Write a suite's stage-1 scenes as epdms-scene/1 files", false},
    {"render", "Draw what a sensor-based planner sees of one scene (PNG)", false},
    {"vocab", "Build a GTRS trajectory vocabulary by k-means++ over a suite's drives", false},
    {"collect", "Collect a GTRS training dataset: views, status, labels", false},
    {"train", "Train the GTRS-Dense scorer on a collected dataset", false},
    {"video", "Write an MP4 of a closed-loop drive (replayed)", false},
    {"sweep", "Run a planner over settings of one rig or view axis and report the score curve",
     false},
    {"compare", "Compare two runs: score delta with a scenario-bootstrap CI, flips, per tag", true},
    {"report", "Write a run's or a sweep folder's HTML report (self-contained)", true},
    {"runs", "List the runs in the results store, newest first", true},
    {"import", "Record existing results folders in the store", true},
};

inline const CommandInfo& Command(std::string_view name) {
  for (const CommandInfo& c : kCommands)
    if (name == c.name) return c;
  throw core::ProgrammerError("no command '" + std::string(name) + "' in bench/command_list.h");
}

inline std::string Describe(std::string_view name) { return Command(name).description; }

}  // namespace gtrs::bench
