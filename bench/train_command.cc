#include "bench/train_command.h"

#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <ostream>

#include "bench/command_list.h"
#include "bench/revision.h"
#include "planner/gtrs/diffusion_policy.h"
#include "planner/gtrs/train_run.h"

namespace gtrs::bench {

void RunTrain(const TrainArgs& args, std::ostream& out, std::ostream& progress) {
  planner::TrainSummary s;
  std::string out_dir;
  if (planner::TrainConfigKind(args.config_path) == "gtrs-dp") {
    planner::DpTrainRunConfig c = planner::ReadDpTrainConfig(args.config_path);
    c.revision = HarnessRevision();
    s = planner::RunDpTraining(c, progress, args.progress);
    out_dir = c.out_dir;
  } else {
    planner::TrainRunConfig c = planner::ReadTrainConfig(args.config_path);
    c.revision = HarnessRevision();
    s = planner::RunTraining(c, progress, args.progress);
    out_dir = c.out_dir;
  }
  out << "trained " << s.steps << " steps (" << s.resumed_from << " resumed) in " << s.seconds
      << " s, " << s.frames_per_s << " frames/s; loss " << s.first_loss << " -> " << s.last_loss
      << "; checkpoint in " << out_dir << "\n";
}

void AddTrainCommand(CLI::App& app) {
  auto train = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand("train", Describe("train"));
  cmd->add_option(
         "--config", train->config_path,
         "Training config (JSON): the scorer's (planner/gtrs/train_run.h), or with \"kind\": "
         "\"gtrs-dp\" the generator's (planner/gtrs/diffusion_policy.h)")
      ->required();
  cmd->add_flag("!--no-progress", train->progress, "No progress bar");
  cmd->callback([train] { RunTrain(*train, std::cout, std::cerr); });
}

}  // namespace gtrs::bench
