// gtrs-bench: the command-line entry point of GTRS Bench.

#include <CLI/CLI.hpp>
#include <iostream>

#include "bench/score_command.h"
#include "core/error.h"

int main(int argc, char** argv) {
  CLI::App app{"GTRS Bench: EPDMS scoring and closed-loop evaluation of driving planners"};
  app.require_subcommand(1);

  gtrs::bench::ScoreArgs score;
  CLI::App* cmd = app.add_subcommand("score", "Score a scene's candidate trajectories with EPDMS");
  cmd->add_option("scene", score.scene_path, "Scene file (epdms-scene/1 JSON)")->required();
  cmd->add_option("--prev", score.prev_path,
                  "The scene 0.5 s earlier with the same candidates, for EC");
  cmd->add_option("--threads", score.threads, "Scoring threads")->capture_default_str();
  cmd->add_option("--format", score.format, "Output format: json or csv")->capture_default_str();
  cmd->add_option("--out", score.out_path, "Output file (default: standard output)");
  cmd->add_flag("!--no-human-filter", score.human_filter,
                "Do not apply NAVSIM's human filter to original scenes");

  CLI11_PARSE(app, argc, argv);
  try {
    if (cmd->parsed()) gtrs::bench::RunScore(score, std::cout);
  } catch (const gtrs::core::InputError& e) {
    std::cerr << "gtrs-bench: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gtrs-bench: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
