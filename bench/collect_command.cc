#include "bench/collect_command.h"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "bench/command_list.h"
#include "bench/revision.h"
#include "bench/workers.h"
#include "core/error.h"
#include "core/files.h"
#include "core/png.h"
#include "core/rotated_frame.h"
#include "core/scene_io.h"
#include "core/sha256.h"
#include "metrics/epdms.h"
#include "planner/driving_command.h"
#include "planner/gtrs/dataset.h"
#include "planner/gtrs/scorer.h"
#include "planner/gtrs/vocabulary.h"
#include "scenarios/suite_io.h"
#include "sim/expert_drive.h"
#include "sim/render/camera_rig.h"
#include "sim/render/sensors.h"

namespace gtrs::bench {

// The scorer's BEV head classifies the rasters this command stores.
static_assert(planner::kBevClasses == render::kBevNumClasses);

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string SafeName(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return out;
}

std::vector<double> ParseRotations(const std::string& text) {
  std::vector<double> out;
  if (text.empty()) return out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    core::Require(
        used == item.size() && std::isfinite(v) && std::abs(v) <= 180.0 && v != 0.0, "--rotations",
        "expected non-zero degrees in [-180, 180] separated by commas, got '" + item + "'");
    out.push_back(v);
  }
  return out;
}

// The frame indices of a scenario's drive: t0 + j * interval.
std::vector<int> FrameIndices(const scenarios::Scenario& s, int interval_steps, int t0) {
  std::vector<int> out;
  const int last = static_cast<int>(std::lround(s.duration_s / sim::kStepS));
  for (int k = 0; k <= last; k += interval_steps) out.push_back(t0 + k);
  return out;
}

// Identity of a collection: what a resumed run must agree on.
bool SameCollection(const planner::DatasetManifest& a, const planner::DatasetManifest& b) {
  return a.suite_hash == b.suite_hash && a.vocab_hash == b.vocab_hash &&
         a.candidates == b.candidates && a.frame_interval_s == b.frame_interval_s &&
         a.rotations_deg == b.rotations_deg && a.view_width == b.view_width &&
         a.view_height == b.view_height && a.back_view == b.back_view && a.metric == b.metric &&
         a.followups == b.followups;
}

}  // namespace

CollectStats RunCollect(const CollectArgs& args, const scenarios::Suite& suite,
                        const sim::WorldFactory& factory, std::ostream& out,
                        std::ostream& progress) {
  core::Require(args.jobs >= 1, "--jobs", "must be at least 1, got " + std::to_string(args.jobs));
  core::Require(args.threads >= 1, "--threads",
                "must be at least 1, got " + std::to_string(args.threads));
  const int interval = static_cast<int>(std::lround(args.frame_interval_s / sim::kStepS));
  core::Require(
      interval >= 1 && std::abs(interval * sim::kStepS - args.frame_interval_s) < 1e-9,
      "--frame-interval-s",
      "must be a positive multiple of 0.1 s, got " + std::to_string(args.frame_interval_s));
  core::Require(!args.out_dir.empty(), "--out", "a dataset folder is required");
  const std::vector<double> rotations = ParseRotations(args.rotations);
  // Labels are a frame's sub-scores: versions that differ only in the score
  // or in aggregation label alike, so only the two that differ are taken.
  const metrics::MetricVersion metric = metrics::ParseMetricVersion(args.metric, "--metric");
  core::Require(
      metric == metrics::MetricVersion::kEpdms || metric == metrics::MetricVersion::kPdmsV1,
      "--metric",
      args.metric +
          " labels as navsim-v2-epdms does (it differs in the score or in the "
          "aggregation, which labels do not hold): use navsim-v2-epdms or "
          "navsim-v1-pdms");
  core::Require(args.followups >= 0 && args.followups <= 16, "--followups",
                "must be in [0, 16], got " + std::to_string(args.followups));
  // Expert frames are stored clean; follow-up frames as stage 2 shows them.
  scenarios::Suite no_specs;
  no_specs.file = suite.file;
  no_specs.degrade_stage1 = "none";
  no_specs.degrade_stage2 = args.followups > 0 ? suite.degrade_stage2 : "none";
  render::SensorOptions sensor_options = SensorOptionsFor(args.views, no_specs);
  core::Require(sensor_options.views.perturbation.identity(), "--rotation",
                "collect renders the unrotated rig and the --rotations views; give angles there");
  sensor_options.back = args.back;
  const planner::Vocabulary vocabulary = planner::ReadVocabulary(args.vocab_path);
  const uint32_t candidates = static_cast<uint32_t>(vocabulary.size());

  std::vector<scenarios::Scenario> todo = suite.scenarios;
  if (args.limit > 0 && static_cast<size_t>(args.limit) < todo.size()) todo.resize(args.limit);
  const ShardSpec shard = ParseShard(args.shard);
  std::vector<std::string> all_names;
  for (const scenarios::Scenario& s : todo) all_names.push_back(s.name);
  if (shard.count > 1)
    std::erase_if(todo, [&](const scenarios::Scenario& s) {
      return ShardOf(s.name, shard.count) != shard.index;
    });

  planner::DatasetManifest manifest;
  manifest.suite_name = suite.name;
  manifest.suite_hash = suite.hash;
  manifest.vocab_file = fs::path(args.vocab_path).filename().string();
  manifest.vocab_hash = planner::VocabularyHash(vocabulary);
  manifest.candidates = candidates;
  manifest.revision = HarnessRevision();
  manifest.frame_interval_s = args.frame_interval_s;
  manifest.rotations_deg = rotations;
  manifest.view_width = sensor_options.views.width;
  manifest.view_height = sensor_options.views.height;
  manifest.back_view = args.back;
  manifest.metric = metrics::VersionInfo(metric).name;
  manifest.followups = args.followups;
  if (shard.count > 1) {
    manifest.shard_index = shard.index;
    manifest.shard_count = shard.count;
    manifest.shard_scenarios = all_names;
  }

  const fs::path dir(args.out_dir);
  if (fs::exists(dir / "dataset.json")) {
    const planner::DatasetManifest existing = planner::ReadDatasetManifest(dir.string());
    core::Require(SameCollection(existing, manifest) && existing.shard_index == shard.index &&
                      existing.shard_count == shard.count,
                  (dir / "dataset.json").string(),
                  "this folder holds a dataset of another suite, vocabulary or options (or "
                  "another shard); collect into a fresh folder");
  }
  core::CreateFolders((dir / "shards").string());
  if (args.scenes) core::CreateFolders((dir / "scenes").string());
  planner::WriteDatasetManifest(dir.string(),
                                manifest);  // no shards yet: marks the folder as this collection's

  const auto t_start = Clock::now();
  // One rig per view, warmed here so that every worker inherits compiled
  // GL pipelines.
  std::vector<std::unique_ptr<render::SensorRig>> rigs;
  {
    render::SensorOptions o = sensor_options;
    rigs.push_back(std::make_unique<render::SensorRig>(o));
    for (double r : rotations) {
      o.views.perturbation.yaw_deg = r;
      rigs.push_back(std::make_unique<render::SensorRig>(o));
    }
    for (auto& rig : rigs) rig->Render(core::Scene{}, false);
  }
  const core::CandidateSet base = vocabulary.ToCandidates();
  std::vector<core::CandidateSet> view_candidates{base};
  for (double r : rotations) {
    // The vocabulary read in the rotated rig's frame, put back in the ego
    // frame for scoring.
    core::Trajectory all{base.interval, base.poses};
    core::CandidateSet c = base;
    c.poses = core::FromRotatedFrame(all, r).poses;
    view_candidates.push_back(std::move(c));
  }

  auto shard_path = [&](const scenarios::Scenario& s) {
    return dir / "shards" / (SafeName(s.name) + ".gds");
  };
  auto task = [&](size_t i) {
    const scenarios::Scenario& s = todo[i];
    nlohmann::json stats = {{"resumed", false}, {"frames", 0}, {"label_s", 0.0}, {"render_s", 0.0}};
    const fs::path path = shard_path(s);
    const std::vector<int> frames = FrameIndices(s, interval, 20);
    if (fs::exists(path)) {
      try {
        const auto existing = planner::ReadDatasetShard(path.string());
        if (existing.size() == frames.size() * (1 + static_cast<size_t>(args.followups))) {
          stats["resumed"] = true;
          stats["frames"] = existing.size();
          return stats.dump();
        }
      } catch (const core::InputError&) {
        // A damaged shard is collected again.
      }
    }
    sim::FollowUpOptions followups;
    followups.count = args.followups;
    followups.scratch_dir = (dir / ".work" / ("followups_" + SafeName(s.name))).string();
    sim::ExpertDrive drive;
    try {
      drive = sim::RecordExpertDrive(s, factory, s.duration_s, frames, 100.0, followups);
    } catch (const std::exception& e) {
      stats["error"] = e.what();
      return stats.dump();
    }
    fs::remove_all(followups.scratch_dir);
    metrics::ScoreOptions score;
    score.version = metric;
    score.human_filter = metrics::VersionInfo(metric).filter != metrics::HumanFilterRule::kNone;
    score.threads = args.threads;
    double label_s = 0.0, render_s = 0.0;
    std::vector<planner::DatasetFrame> out_frames;
    // A frame of `scene` (an expert frame, or a synthetic follow-up: no
    // human filter, stage-2 views), rendered and labelled for every view.
    auto add_frame = [&](core::Scene scene, const std::string& token, double time_s) {
      scene.token = token;
      const bool synthetic = scene.kind == core::SceneKind::kSynthetic;
      planner::DatasetFrame f;
      f.token = token;
      f.scenario = s.name;
      f.time_s = time_s;
      f.vx = scene.ego.vx, f.vy = scene.ego.vy, f.ax = scene.ego.ax, f.ay = scene.ego.ay;
      f.command = static_cast<int>(planner::CommandFromRoute(scene));
      f.future = scene.human->poses;
      f.synthetic = synthetic;
      for (size_t v = 0; v < view_candidates.size(); ++v) {
        planner::DatasetFrameView view;
        view.rotation_deg = v == 0 ? 0.0 : rotations[v - 1];
        auto t = Clock::now();
        const core::CameraViews cams = rigs[v]->Render(scene, synthetic);
        view.front_png = core::EncodePng(cams.front);
        if (!cams.back.empty()) view.back_png = core::EncodePng(cams.back);
        view.bev_png = core::EncodePng(cams.bev);
        render_s += Seconds(t);
        t = Clock::now();
        scene.candidates = view_candidates[v];
        if (args.scenes && v == 0)
          core::WriteScene(scene, (dir / "scenes" / (SafeName(token) + ".json")).string());
        const metrics::SceneScores scores = metrics::ScoreScene(scene, score);
        view.labels.reserve(static_cast<size_t>(candidates) * planner::kNumLabels);
        for (const metrics::MetricScores& m : scores.candidates)
          for (metrics::Metric label : planner::kLabelMetrics)
            view.labels.push_back(
                planner::ToHalf(static_cast<float>(m.*metrics::Info(label).field)));
        label_s += Seconds(t);
        f.views.push_back(std::move(view));
      }
      out_frames.push_back(std::move(f));
    };
    for (size_t j = 0; j < frames.size(); ++j) {
      const std::string token = s.name + "/d" + std::to_string(j);
      const double time_s = drive.timeline[frames[j]].time_s;
      add_frame(sim::ExpertFrame(drive, frames[j], token), token, time_s);
      // The follow-ups start one step later (the ego is placed, then stepped).
      const auto it = drive.followups.find(frames[j]);
      for (size_t i = 0; it != drive.followups.end() && i < it->second.size(); ++i)
        add_frame(it->second[i], token + "/f" + std::to_string(i), time_s + sim::kStepS);
    }
    planner::WriteDatasetShard(path.string(), out_frames, candidates);
    stats["frames"] = out_frames.size();
    stats["label_s"] = label_s;
    stats["render_s"] = render_s;
    return stats.dump();
  };
  const fs::path work = dir / ".work";
  core::CreateFolders(work.string());
  std::vector<std::string> crash;
  const std::vector<std::string> texts =
      RunWorkers(todo.size(), args.jobs, work, task, args.progress, out, progress, &crash, nullptr,
                 [&todo](size_t i) { return "scenario " + todo[i].name; });
  fs::remove_all(work);

  CollectStats st;
  size_t new_frames = 0;
  for (size_t i = 0; i < todo.size(); ++i) {
    if (!crash[i].empty()) throw sim::SimulatorError("scenario " + todo[i].name + ": " + crash[i]);
    const nlohmann::json j = nlohmann::json::parse(texts[i]);
    if (j.contains("error")) {
      // A scenario the simulator fails on is left out, and said so.
      out << "skipped " << todo[i].name << ": " << j["error"].get<std::string>() << "\n";
      ++st.scenarios_skipped;
      continue;
    }
    st.frames += j["frames"].get<size_t>();
    (j["resumed"].get<bool>() ? st.scenarios_resumed : st.scenarios_collected) += 1;
    st.label_s += j["label_s"].get<double>();
    st.render_s += j["render_s"].get<double>();
    if (!j["resumed"].get<bool>()) new_frames += j["frames"].get<size_t>();
    if (!j["resumed"].get<bool>())
      st.candidates_labelled += j["frames"].get<size_t>() * candidates * view_candidates.size();
    const fs::path path = shard_path(todo[i]);
    const std::string bytes = ReadFile(path);
    manifest.shards.push_back({todo[i].name, "shards/" + path.filename().string(),
                               j["frames"].get<uint32_t>(), bytes.size(), core::Sha256Hex(bytes)});
  }
  planner::WriteDatasetManifest(dir.string(), manifest);
  st.wall_s = Seconds(t_start);
  uint64_t total = 0;
  for (const auto& e : manifest.shards) total += e.bytes;
  out << std::fixed << std::setprecision(1) << st.frames << " frames (" << todo.size()
      << " scenarios, " << st.scenarios_resumed << " resumed, " << st.scenarios_skipped
      << " skipped) in " << dir.string() << ", " << total / 1e6 << " MB; " << st.wall_s
      << " s wall on " << args.jobs << " job(s)";
  if (st.label_s > 0)
    out << std::setprecision(0) << "; " << st.candidates_labelled / st.label_s
        << " candidates labelled/s per worker, " << std::setprecision(2) << new_frames / st.wall_s
        << " frames collected/s";
  out << "\n";
  return st;
}

void MergeDatasetShards(const std::vector<std::string>& dirs, const std::string& out_dir,
                        std::ostream& out) {
  core::Require(!dirs.empty(), "merge", "no dataset shard folders given");
  std::vector<planner::DatasetManifest> parts;
  for (const std::string& d : dirs) {
    parts.push_back(planner::ReadDatasetManifest(d));
    core::Require(parts.back().shard_count > 1, (fs::path(d) / "dataset.json").string(),
                  "is not a dataset shard (collect with --shard I/N)");
  }
  const planner::DatasetManifest& first = parts[0];
  const int count = first.shard_count;
  std::vector<int> holder(static_cast<size_t>(count), -1);
  for (size_t k = 0; k < parts.size(); ++k) {
    const planner::DatasetManifest& m = parts[k];
    core::Require(SameCollection(first, m) && m.shard_count == count &&
                      m.shard_scenarios == first.shard_scenarios && m.revision == first.revision,
                  dirs[k],
                  "is a shard of another collection than " + dirs[0] +
                      " (suite, vocabulary, options, shard count or revision differ)");
    int& h = holder[static_cast<size_t>(m.shard_index)];
    core::Require(h < 0, dirs[k],
                  "is shard " + std::to_string(m.shard_index) + " of " + std::to_string(count) +
                      ", as " + (h < 0 ? std::string() : dirs[static_cast<size_t>(h)]) + " is");
    h = static_cast<int>(k);
  }
  for (int i = 0; i < count; ++i)
    core::Require(holder[static_cast<size_t>(i)] >= 0, "merge",
                  "shard " + std::to_string(i) + " of " + std::to_string(count) +
                      " is missing (give every shard's folder)");
  const fs::path to(out_dir);
  core::Require(!fs::exists(to / "dataset.json"), out_dir,
                "holds a dataset already; merge into a fresh folder");
  // Entries in the whole collection's order, each file checked before any is copied.
  std::map<std::string, std::pair<size_t, planner::DatasetShardEntry>> by_scenario;
  for (size_t k = 0; k < parts.size(); ++k)
    for (const planner::DatasetShardEntry& e : parts[k].shards) by_scenario[e.scenario] = {k, e};
  planner::DatasetManifest merged = first;
  merged.shards.clear();
  merged.shard_index = 0;
  merged.shard_count = 1;
  merged.shard_scenarios.clear();
  uint64_t bytes_total = 0;
  std::vector<std::pair<fs::path, fs::path>> copies;
  for (const std::string& name : first.shard_scenarios) {
    const auto it = by_scenario.find(name);
    if (it == by_scenario.end()) continue;  // skipped by its shard (the simulator failed)
    const auto& [k, e] = it->second;
    const fs::path from = fs::path(dirs[k]) / e.file;
    const std::string bytes = ReadFile(from);
    core::Require(bytes.size() == e.bytes && core::Sha256Hex(bytes) == e.sha256, from.string(),
                  "does not match its manifest (size or SHA-256); collect that shard again");
    copies.emplace_back(from, to / e.file);
    bytes_total += bytes.size();
    merged.shards.push_back(e);
  }
  core::CreateFolders((to / "shards").string());
  for (const auto& [from, dest] : copies)
    fs::copy_file(from, dest, fs::copy_options::overwrite_existing);
  // Scene files (collect --scenes), where the shards have them.
  for (const std::string& d : dirs)
    if (fs::is_directory(fs::path(d) / "scenes")) {
      core::CreateFolders((to / "scenes").string());
      for (const auto& f : fs::directory_iterator(fs::path(d) / "scenes"))
        fs::copy_file(f.path(), to / "scenes" / f.path().filename(),
                      fs::copy_options::overwrite_existing);
    }
  planner::WriteDatasetManifest(out_dir, merged);
  out << "merged " << count << " dataset shards (" << merged.shards.size() << " scenarios, "
      << bytes_total / 1e6 << " MB) into " << out_dir << "\n";
}

void AddCollectCommand(CLI::App& app, const sim::WorldFactory& factory) {
  auto col = std::make_shared<CollectArgs>();
  CLI::App* collect_cmd = app.add_subcommand("collect", Describe("collect"));
  collect_cmd->add_option("--suite", col->suite_path, "Suite file (gtrs-suite/1 JSON)")->required();
  collect_cmd
      ->add_option("--metric", col->metric,
                   "Metric version of the labels: navsim-v2-epdms or navsim-v1-pdms")
      ->capture_default_str();
  collect_cmd->add_option("--vocab", col->vocab_path, "Vocabulary to label (.npy, (N, 40, 3))")
      ->required();
  collect_cmd->add_option("--out", col->out_dir, "Dataset folder (a rerun into it resumes)")
      ->required();
  collect_cmd->add_option("--jobs", col->jobs, "Worker processes")->capture_default_str();
  collect_cmd->add_option("--threads", col->threads, "Scoring threads per worker")
      ->capture_default_str();
  collect_cmd
      ->add_option("--frame-interval-s", col->frame_interval_s, "Seconds between frames of a drive")
      ->capture_default_str();
  collect_cmd->add_option("--rotations", col->rotations,
                          "Extra rotated views, degrees, e.g. '-20,10,25' (GTRS-Aug)");
  collect_cmd->add_flag("--back", col->back, "Also store the stitched back view");
  collect_cmd
      ->add_option("--followups", col->followups,
                   "Per frame, K synthetic frames from perturbed starts as stage 2 makes them "
                   "(SUMO's driver from there, reacting traffic, stage-2 views, no human filter)")
      ->capture_default_str();
  collect_cmd->add_flag("--scenes", col->scenes, "Also write each frame's scene file (scenes/)");
  collect_cmd->add_option("--view-size", col->views.view_size, "Stitched view size WIDTHxHEIGHT")
      ->capture_default_str();
  collect_cmd->add_option("--degrade", col->views.degrade,
                          "Degradation spec for the stored views (default: none)");
  collect_cmd->add_option("--limit", col->limit, "Only the first N scenarios");
  collect_cmd->add_option("--shard", col->shard,
                          "I/N: only shard I of N (0-based; by a hash of the scenario name); join "
                          "the folders with gtrs-bench merge");
  collect_cmd->add_flag("!--no-progress", col->progress, "No progress bar");
  collect_cmd->callback([col, factory] {
    RunCollect(*col, scenarios::LoadSuite(col->suite_path), factory, std::cout, std::cerr);
  });
}

}  // namespace gtrs::bench
