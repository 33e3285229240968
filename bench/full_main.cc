// gtrs-bench-full: every command of GTRS Bench, with the simulator, the
// renderer and libtorch linked in. Users call gtrs-bench (bench/main.cc),
// which runs the light commands itself and hands the others here with the
// same arguments. Each command declares its own flags
// (bench/<name>_command.cc); this file only puts them together, gives the
// simulator commands SUMO worlds and maps errors to exit statuses (1: compare
// --fail-if-worse tripped, 2: bad input, 3: an internal error).

#include <CLI/CLI.hpp>
#include <iostream>

#include "bench/cache_command.h"
#include "bench/cli_main.h"
#include "bench/collect_command.h"
#include "bench/compare_command.h"
#include "bench/compare_pictures.h"
#include "bench/export_command.h"
#include "bench/mpi/mpi_run.h"
#include "bench/render_command.h"
#include "bench/run_command.h"
#include "bench/score_command.h"
#include "bench/sweep_command.h"
#include "bench/train_command.h"
#include "bench/video_command.h"
#include "bench/vocab_command.h"
#include "core/error.h"
#include "sim/sumo/sumo_world.h"

int main(int argc, char** argv) {
  namespace bench = gtrs::bench;
  CLI::App app{"GTRS Bench: EPDMS scoring and closed-loop evaluation of driving planners"};
  app.name("gtrs-bench");
  app.require_subcommand(1);
  // Every world starts from SUMO's state at its handover, cached or not
  // (bench/cache_command.h); the simulator commands' cache flags set this.
  bench::StateCacheSettings cache;
  const gtrs::sim::WorldFactory sumo = [&cache](const gtrs::scenarios::Scenario& s) {
    gtrs::sim::SumoOptions options;
    options.start = gtrs::sim::SumoOptions::Start::kFromState;
    if (cache.use) options.cache_dir = cache.dir;
    return gtrs::sim::OpenSumoWorld(s, options);
  };
  bench::AddScoreCommand(app);
  bench::AddRunCommand(app, sumo, bench::RunSuiteOverMpi);
  bench::AddMergeCommand(app);
  bench::AddExportCommand(app, sumo);
  bench::AddRenderCommand(app, sumo);
  bench::AddVocabCommand(app, sumo);
  bench::AddCollectCommand(app, sumo);
  bench::AddTrainCommand(app);
  bench::AddVideoCommand(app, sumo);
  bench::AddSweepCommand(app, sumo);
  bench::AddCacheCommand(app, sumo, gtrs::sim::CheckCachedState, &cache);
  for (const char* name : {"run", "export-scenes", "render", "vocab", "collect", "video", "sweep"})
    bench::AddStateCacheFlags(*app.get_subcommand(name), &cache);
  int status = 0;
  bench::AddResultsCommands(app, bench::ReplayedFlipPictures(sumo), &status);
  return bench::RunCommandLine(app, argc, argv, status);
}
