#pragma once

// `gtrs-bench export-scenes --suite FILE --out DIR [--jobs N] [--limit N]`:
// the stage-1 scenes (b and a) of every scenario as `epdms-scene/1` files,
// with PDM-Closed's trajectory as reference and candidate, the expert's
// future as human.

#include <iosfwd>
#include <string>

#include "bench/workers.h"
#include "scenarios/scenario.h"
#include "sim/evaluation.h"

namespace CLI {
class App;
}

namespace gtrs::bench {

struct ExportArgs {
  std::string suite_path;
  std::string out_dir;
  int jobs = DefaultJobs();  // worker processes: the machine's cores
  int limit = 0;
  bool progress = true;
};

// Returns the number of scenes written; scenarios the simulator fails on
// are reported on `out` and skipped.
int RunExport(const ExportArgs& args, const scenarios::Suite& suite,
              const sim::WorldFactory& factory, std::ostream& out, std::ostream& progress);

// Adds `gtrs-bench export-scenes` and its flags to `app`; its runs use worlds from `factory`.
void AddExportCommand(CLI::App& app, const sim::WorldFactory& factory);

}  // namespace gtrs::bench
