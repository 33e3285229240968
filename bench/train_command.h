#pragma once

// gtrs-bench train: trains the GTRS-Dense scorer on a collected dataset
// from a training config (planner/gtrs/train_run.h); a rerun into the same
// folder resumes.

#include <iosfwd>
#include <string>

namespace CLI {
class App;
}

namespace gtrs::bench {

struct TrainArgs {
  std::string config_path;  // training config (JSON)
  bool progress = true;     // a progress bar on standard error
};

// Trains and prints one line on `out` (steps, speed, loss, checkpoint).
void RunTrain(const TrainArgs& args, std::ostream& out, std::ostream& progress);

// Adds `gtrs-bench train` and its flags to `app`.
void AddTrainCommand(CLI::App& app);

}  // namespace gtrs::bench
