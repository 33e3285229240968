// gtrs-bench: the command-line entry point of GTRS Bench.

#include <CLI/CLI.hpp>
#include <iostream>

#include "bench/collect_command.h"
#include "bench/export_command.h"
#include "bench/render_command.h"
#include "bench/revision.h"
#include "bench/run_command.h"
#include "bench/score_command.h"
#include "bench/vocab_command.h"
#include "planner/gtrs/train_run.h"
#include "core/error.h"
#include "scenarios/suite_io.h"
#include "sim/sumo/sumo_world.h"

namespace {

gtrs::sim::WorldFactory SumoFactory() {
  return [](const gtrs::scenarios::Scenario& s) { return gtrs::sim::OpenSumoWorld(s); };
}

// The camera-view flags `run` and `render` share.
void AddViewOptions(CLI::App* cmd, gtrs::bench::ViewArgs& v) {
  cmd->add_option("--rotation", v.rotation_deg, "Turn the camera rig by DEG about the vertical axis (positive: left)");
  cmd->add_option("--pitch", v.pitch_deg, "Tilt the rig by DEG (positive: up)");
  cmd->add_option("--roll", v.roll_deg, "Roll the rig by DEG (positive: left side up)");
  cmd->add_option("--shift", v.shift, "Move the rig by DX,DY,DZ metres (ego frame: forward, left, up)");
  cmd->add_option("--degrade", v.degrade,
                  "Degradation spec for every scene's views, e.g. 'gauss:sigma=2,jpeg:quality=30,seed=1' "
                  "(default: the suite's per-stage specs; sim/render/degrade.h)");
  cmd->add_option("--view-size", v.view_size, "Stitched view size WIDTHxHEIGHT")->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"GTRS Bench: EPDMS scoring and closed-loop evaluation of driving planners"};
  app.require_subcommand(1);

  gtrs::bench::ScoreArgs score;
  CLI::App* score_cmd = app.add_subcommand("score", "Score a scene's candidate trajectories with EPDMS");
  score_cmd->add_option("scene", score.scene_path, "Scene file (epdms-scene/1 JSON)")->required();
  score_cmd->add_option("--prev", score.prev_path, "The scene 0.5 s earlier with the same candidates, for EC");
  score_cmd->add_option("--threads", score.threads, "Scoring threads")->capture_default_str();
  score_cmd->add_option("--format", score.format, "Output format: json or csv")->capture_default_str();
  score_cmd->add_option("--out", score.out_path, "Output file (default: standard output)");
  score_cmd->add_flag("!--no-human-filter", score.human_filter,
                      "Do not apply NAVSIM's human filter to original scenes");

  gtrs::bench::RunArgs run;
  CLI::App* run_cmd = app.add_subcommand("run", "Run a planner on a scenario suite with SUMO traffic");
  run_cmd->add_option("--suite", run.suite_path, "Suite file (gtrs-suite/1 JSON)")->required();
  run_cmd->add_option("--planner", run.planner, "A registered planner (planner/README.md)")
      ->check(CLI::IsMember(gtrs::bench::PlannerNames()))
      ->capture_default_str();
  run_cmd->add_option("--mode", run.mode, "Evaluation mode")
      ->check(CLI::IsMember({"two-stage", "closed-loop"}))
      ->capture_default_str();
  run_cmd->add_option("--traffic", run.traffic, "Traffic in stage-2 rollouts (two-stage)")
      ->check(CLI::IsMember({"reactive", "log-replay"}))
      ->capture_default_str();
  run_cmd->add_option("--jobs", run.jobs, "Worker processes")->capture_default_str();
  run_cmd->add_option("--out", run.out_dir, "Results folder (default: results/<suite>_<planner>_<mode>)");
  run_cmd->add_option("--limit", run.limit, "Only the first N scenarios");
  run_cmd->add_flag("!--no-human-filter", run.human_filter, "Do not apply NAVSIM's human filter");
  run_cmd->add_flag("!--no-progress", run.progress, "No progress bar");
  run_cmd->add_option("--diagnostics", run.diagnostics_dir,
                      "Closed loop: per-plan pose, SUMO lane, route and failure details in DIR/<scenario>/plans.csv, "
                      "failing plans as scene files");
  AddViewOptions(run_cmd, run.views);
  run_cmd->add_option("--checkpoint", run.planner_args.checkpoint, "gtrs-dense: a `gtrs-bench train` folder")
      ->capture_default_str();
  run_cmd->add_option("--vocab", run.planner_args.vocab, "gtrs-dense, random-vocab: the candidate vocabulary (V_L)")
      ->capture_default_str();
  run_cmd->add_option("--variant", run.planner_args.variant, "gtrs-dense: hydra-mdp, gtrs-dense or gtrs-aug weights")
      ->capture_default_str();
  run_cmd->add_option("--candidate-block", run.planner_args.candidate_block,
                      "gtrs-dense: candidates attend within strided blocks of this size (-1: as many as the "
                      "checkpoint was trained on, 0: the whole set)")
      ->capture_default_str();

  gtrs::bench::ExportArgs exp;
  CLI::App* export_cmd = app.add_subcommand("export-scenes", "Write a suite's stage-1 scenes as epdms-scene/1 files");
  export_cmd->add_option("--suite", exp.suite_path, "Suite file (gtrs-suite/1 JSON)")->required();
  export_cmd->add_option("--out", exp.out_dir, "Output folder")->required();
  export_cmd->add_option("--jobs", exp.jobs, "Worker processes")->capture_default_str();
  export_cmd->add_option("--limit", exp.limit, "Only the first N scenarios");
  export_cmd->add_flag("!--no-progress", exp.progress, "No progress bar");

  gtrs::bench::RenderArgs ren;
  CLI::App* render_cmd = app.add_subcommand("render", "Draw what a sensor-based planner sees of one scene (PNG)");
  render_cmd->add_option("--suite", ren.suite_path, "Suite file (gtrs-suite/1 JSON)");
  render_cmd->add_option("--scene", ren.token, "Scene token: SCENARIO/a, SCENARIO/b, SCENARIO/f<i>/now|prev");
  render_cmd->add_option("--scene-file", ren.scene_file, "An epdms-scene/1 file instead of a suite scene");
  AddViewOptions(render_cmd, ren.views);
  render_cmd->add_option("--traffic", ren.traffic, "reactive or log-replay")->capture_default_str();
  render_cmd->add_option("--out", ren.out_path, "PNG file to write")->required();

  gtrs::bench::VocabArgs voc;
  CLI::App* vocab_cmd = app.add_subcommand("vocab", "Build a GTRS trajectory vocabulary by k-means++ over a suite's drives");
  vocab_cmd->add_option("--suite", voc.suite_path, "Suite file (gtrs-suite/1 JSON)")->required();
  vocab_cmd->add_option("--k", voc.k, "Number of trajectories (centres)")->capture_default_str();
  vocab_cmd->add_option("--seed", voc.seed, "k-means++ seed")->capture_default_str();
  vocab_cmd->add_option("--out", voc.out_path, "Vocabulary file to write (.npy, (K, 40, 3) float32)")->required();
  vocab_cmd->add_option("--jobs", voc.jobs, "Worker processes for the drives")->capture_default_str();
  vocab_cmd->add_option("--threads", voc.threads, "k-means threads")->capture_default_str();
  vocab_cmd->add_option("--stride-s", voc.stride_s, "A trajectory starts every this many seconds of a drive")
      ->capture_default_str();
  vocab_cmd->add_option("--iterations", voc.iterations, "Most Lloyd iterations")->capture_default_str();
  vocab_cmd->add_option("--limit", voc.limit, "Only the first N scenarios");
  vocab_cmd->add_flag("!--no-progress", voc.progress, "No progress bar");

  gtrs::bench::CollectArgs col;
  CLI::App* collect_cmd = app.add_subcommand("collect", "Collect a GTRS training dataset: views, status, labels");
  collect_cmd->add_option("--suite", col.suite_path, "Suite file (gtrs-suite/1 JSON)")->required();
  collect_cmd->add_option("--vocab", col.vocab_path, "Vocabulary to label (.npy, (N, 40, 3))")->required();
  collect_cmd->add_option("--out", col.out_dir, "Dataset folder (a rerun into it resumes)")->required();
  collect_cmd->add_option("--jobs", col.jobs, "Worker processes")->capture_default_str();
  collect_cmd->add_option("--threads", col.threads, "Scoring threads per worker")->capture_default_str();
  collect_cmd->add_option("--frame-interval-s", col.frame_interval_s, "Seconds between frames of a drive")
      ->capture_default_str();
  collect_cmd->add_option("--rotations", col.rotations, "Extra rotated views, degrees, e.g. '-20,10,25' (GTRS-Aug)");
  collect_cmd->add_flag("--back", col.back, "Also store the stitched back view");
  collect_cmd->add_flag("--scenes", col.scenes, "Also write each frame's scene file (scenes/)");
  collect_cmd->add_option("--view-size", col.views.view_size, "Stitched view size WIDTHxHEIGHT")->capture_default_str();
  collect_cmd->add_option("--degrade", col.views.degrade, "Degradation spec for the stored views (default: none)");
  collect_cmd->add_option("--limit", col.limit, "Only the first N scenarios");
  collect_cmd->add_flag("!--no-progress", col.progress, "No progress bar");

  std::string train_config;
  CLI::App* train_cmd = app.add_subcommand("train", "Train the GTRS-Dense scorer on a collected dataset");
  train_cmd->add_option("--config", train_config, "Training config (JSON; see planner/gtrs/train_run.h)")->required();
  bool train_progress = true;
  train_cmd->add_flag("!--no-progress", train_progress, "No progress bar");

  CLI11_PARSE(app, argc, argv);
  try {
    if (score_cmd->parsed()) gtrs::bench::RunScore(score, std::cout);
    if (run_cmd->parsed())
      gtrs::bench::RunSuite(run, gtrs::scenarios::LoadSuite(run.suite_path), SumoFactory(), std::cout, std::cerr);
    if (train_cmd->parsed()) {
      gtrs::gtrs_scorer::TrainRunConfig c = gtrs::gtrs_scorer::ReadTrainConfig(train_config);
      c.revision = gtrs::bench::HarnessRevision();
      const auto s = gtrs::gtrs_scorer::RunTraining(c, std::cerr, train_progress);
      std::cout << "trained " << s.steps << " steps (" << s.resumed_from << " resumed) in " << s.seconds
                << " s, " << s.frames_per_s << " frames/s; loss " << s.first_loss << " -> " << s.last_loss
                << "; checkpoint in " << c.out_dir << "\n";
    }
    if (vocab_cmd->parsed())
      gtrs::bench::RunVocab(voc, gtrs::scenarios::LoadSuite(voc.suite_path), SumoFactory(), std::cout, std::cerr);
    if (collect_cmd->parsed())
      gtrs::bench::RunCollect(col, gtrs::scenarios::LoadSuite(col.suite_path), SumoFactory(), std::cout, std::cerr);
    if (render_cmd->parsed()) gtrs::bench::RunRender(ren, SumoFactory(), std::cout);
    if (export_cmd->parsed())
      gtrs::bench::RunExport(exp, gtrs::scenarios::LoadSuite(exp.suite_path), SumoFactory(), std::cout, std::cerr);
  } catch (const gtrs::core::InputError& e) {
    std::cerr << "gtrs-bench: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gtrs-bench: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
