// gtrs-bench: the command-line entry point of GTRS Bench. This executable
// links only what scoring and the results commands need, so that `--help`,
// `score`, `compare`, `report`, `runs` and `import` start in milliseconds;
// every other command (and compare --html, which replays scenes) is handed,
// with the same arguments, to gtrs-bench-full in the same folder, which has
// the simulator, the renderer and libtorch (bench/full_main.cc). The command
// list is bench/command_list.h. Exit statuses: 1 compare --fail-if-worse
// tripped, 2 bad input, 3 an internal error.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <string_view>

#include "bench/cli_main.h"
#include "bench/command_list.h"
#include "bench/compare_command.h"
#include "bench/score_command.h"
#include "core/error.h"

namespace {

namespace fs = std::filesystem;

// The command the arguments name (the first that is not an option), or "".
std::string_view CommandOf(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (argv[i][0] != '-') return argv[i];
  return {};
}

bool RunsHere(std::string_view command, int argc, char** argv) {
  if (command.empty()) return true;  // help, or the list of commands
  bool known = false, light = false;
  for (const gtrs::bench::CommandInfo& c : gtrs::bench::kCommands)
    if (command == c.name) known = true, light = c.light;
  if (!known) return true;  // CLI11 says what is wrong
  if (command == "compare")
    for (int i = 1; i < argc; ++i)
      if (std::string_view(argv[i]).substr(0, 6) == "--html") return false;
  return light;
}

// Replaces this process with gtrs-bench-full beside this executable.
int HandOver(char** argv) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const fs::path full = (ec ? fs::path(argv[0]) : self).parent_path() / "gtrs-bench-full";
  ::execv(full.c_str(), argv);
  std::cerr << "gtrs-bench: error: cannot start " << full.string() << " (" << std::strerror(errno)
            << "); it runs the simulator, rendering and training commands and is built beside "
               "gtrs-bench\n";
  return 3;
}

}  // namespace

int main(int argc, char** argv) {
  namespace bench = gtrs::bench;
  if (!RunsHere(CommandOf(argc, argv), argc, argv)) return HandOver(argv);
  CLI::App app{"GTRS Bench: EPDMS scoring and closed-loop evaluation of driving planners"};
  app.name("gtrs-bench");
  app.require_subcommand(1);
  bench::AddScoreCommand(app);
  int status = 0;
  bench::AddResultsCommands(app, nullptr, &status);
  // The other commands, for the list in --help only: naming one hands over
  // before parsing.
  for (const bench::CommandInfo& c : bench::kCommands)
    if (!c.light) app.add_subcommand(c.name, c.description);
  return bench::RunCommandLine(app, argc, argv, status);
}
