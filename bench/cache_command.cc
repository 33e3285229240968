#include "bench/cache_command.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <ostream>

#include "bench/command_list.h"
#include "core/error.h"
#include "core/files.h"
#include "scenarios/suite_io.h"

namespace gtrs::bench {

namespace {

using State = sim::CachedStateCheck::State;

const char* StateName(State s) {
  switch (s) {
    case State::kMissing:
      return "missing";
    case State::kValid:
      return "cached";
    case State::kStale:
      return "stale";
    case State::kDamaged:
      return "damaged";
  }
  return "?";
}

}  // namespace

std::string DefaultStateCacheDir() {
  namespace fs = std::filesystem;
  const auto env = [](const char* name) {
    const char* v = std::getenv(name);
    return v && *v ? std::string(v) : std::string();
  };
  fs::path root;
  if (!env("GTRS_CACHE_DIR").empty()) {
    root = env("GTRS_CACHE_DIR");
  } else if (!env("XDG_CACHE_HOME").empty()) {
    root = fs::path(env("XDG_CACHE_HOME")) / "gtrs-bench";
  } else if (!env("HOME").empty()) {
    root = fs::path(env("HOME")) / ".cache" / "gtrs-bench";
  } else {
    return "";
  }
  return (root / "sumo-states").string();
}

void AddStateCacheFlags(CLI::App& cmd, StateCacheSettings* settings) {
  settings->dir = DefaultStateCacheDir();
  CLI::Option* dir = cmd.add_option(
      "--cache-dir", settings->dir,
      "Folder of cached simulator states at each scenario's handover (default: "
      "$GTRS_CACHE_DIR, $XDG_CACHE_HOME/gtrs-bench or ~/.cache/gtrs-bench, + /sumo-states)");
  cmd.add_flag("!--no-cache", settings->use,
               "Compute every scenario's handover state afresh and store none (results are the "
               "same)")
      ->excludes(dir);
  cmd.parse_complete_callback([settings] {
    if (settings->use && !settings->dir.empty()) core::CreateFolders(settings->dir);
  });
}

int RunCache(const CacheArgs& args, const scenarios::Suite& suite, const std::string& cache_dir,
             const sim::WorldFactory& factory, const CachedStateChecker& check, std::ostream& out,
             std::ostream& progress) {
  namespace fs = std::filesystem;
  if (cache_dir.empty())
    throw core::InputError("--cache-dir",
                           "no cache folder: set --cache-dir, $GTRS_CACHE_DIR or $HOME");
  if (args.jobs < 1)
    throw core::InputError("--jobs", "must be at least 1, got " + std::to_string(args.jobs));
  std::vector<scenarios::Scenario> todo = suite.scenarios;
  if (args.limit > 0 && static_cast<size_t>(args.limit) < todo.size()) todo.resize(args.limit);
  // Each task says what it found, a tab, and why (stale, damaged).
  auto task = [&](size_t i) -> std::string {
    const scenarios::Scenario handover = sim::HandoverScenario(todo[i]);
    const sim::CachedStateCheck found = check(handover, cache_dir);
    if (found.state != State::kValid && !args.check_only) factory(handover);  // computes, stores
    return std::string(StateName(found.state)) + "\t" + found.reason;
  };
  const fs::path work = fs::path(cache_dir) / (".work_" + std::to_string(::getpid()));
  core::CreateFolders(work.string());
  std::vector<std::string> crash;
  const std::vector<std::string> texts =
      RunWorkers(todo.size(), args.jobs, work, task, args.progress, out, progress, &crash, nullptr,
                 [&todo](size_t i) { return "scenario " + todo[i].name; });
  std::error_code ignored;
  fs::remove_all(work, ignored);
  size_t width = 0;
  for (const scenarios::Scenario& s : todo) width = std::max(width, s.name.size());
  std::map<std::string, int> counts;
  int failed = 0;
  for (size_t i = 0; i < todo.size(); ++i) {
    out << std::left << std::setw(static_cast<int>(width) + 2) << todo[i].name;
    if (!crash[i].empty()) {
      out << "failed: " << crash[i] << "\n";
      ++failed;
      continue;
    }
    const size_t tab = texts[i].find('\t');
    const std::string state = texts[i].substr(0, tab);
    const std::string reason = tab == std::string::npos ? "" : texts[i].substr(tab + 1);
    ++counts[state];
    if (state == "cached") {
      out << "cached\n";
    } else {
      out << (args.check_only ? state : "computed (was " + state + ")")
          << (reason.empty() ? "" : ": " + reason) << "\n";
    }
  }
  out << todo.size() << " scenarios: " << counts["cached"] << " cached, "
      << (args.check_only ? "" : "computed ") << counts["missing"] << " missing, "
      << counts["stale"] << " stale, " << counts["damaged"] << " damaged, " << failed
      << " failed; cache " << cache_dir << "\n";
  return failed;
}

void AddCacheCommand(CLI::App& app, const sim::WorldFactory& factory,
                     const CachedStateChecker& check, StateCacheSettings* settings) {
  auto args = std::make_shared<CacheArgs>();
  CLI::App* cmd = app.add_subcommand("cache", Describe("cache"));
  cmd->add_option("--suite", args->suite_path, "Suite file (gtrs-suite/1 JSON)")->required();
  cmd->add_option("--jobs", args->jobs, "Worker processes")->capture_default_str();
  cmd->add_option("--limit", args->limit, "Only the first N scenarios");
  cmd->add_flag("--check", args->check_only,
                "Only say which states are cached, missing, stale or damaged");
  cmd->add_flag("!--no-progress", args->progress, "No progress bar");
  AddStateCacheFlags(*cmd, settings);
  cmd->callback([args, factory, check, settings] {
    if (!settings->use)
      throw core::InputError("--no-cache", "the cache command fills the cache; leave it out");
    const int failed = RunCache(*args, scenarios::LoadSuite(args->suite_path), settings->dir,
                                factory, check, std::cout, std::cerr);
    if (failed > 0)
      throw core::InputError(
          args->suite_path, std::to_string(failed) + " scenario(s) could not be warmed up (above)");
  });
}

}  // namespace gtrs::bench
