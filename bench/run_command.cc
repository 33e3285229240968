#include "bench/run_command.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <tuple>

#include "bench/collect_command.h"
#include "bench/command_list.h"
#include "bench/results/run_folder.h"
#include "bench/results/store.h"
#include "bench/revision.h"
#include "bench/score_command.h"
#include "bench/tables.h"
#include "bench/worker_json.h"
#include "bench/workers.h"
#include "core/child_process.h"
#include "core/error.h"
#include "core/files.h"
#include "core/json_reader.h"
#include "core/sha256.h"
#include "metrics/two_stage.h"
#include "scenarios/suite_io.h"
#include "sim/closed_loop.h"

namespace gtrs::bench {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

render::SensorOptions SensorOptionsFor(const ViewArgs& args, const scenarios::Suite& suite) {
  render::SensorOptions o;
  int w = 0, h = 0;
  char x = 0, extra = 0;
  std::istringstream size(args.view_size);
  if (!(size >> w >> x >> h) || x != 'x' || (size >> extra) || w < 8 || h < 8 || w > 8192 ||
      h > 8192)
    throw core::InputError("--view-size", "expected WIDTHxHEIGHT with sides in 8 ... 8192, got '" +
                                              args.view_size + "'");
  o.views.width = w;
  o.views.height = h;
  if (!std::isfinite(args.rotation_deg) || std::abs(args.rotation_deg) > 180.0)
    throw core::InputError(
        "--rotation", "expected degrees in [-180, 180], got " + std::to_string(args.rotation_deg));
  o.views.perturbation.yaw_deg = args.rotation_deg;
  for (const auto& [flag, value, out] :
       {std::tuple{"--pitch", args.pitch_deg, &o.views.perturbation.pitch_deg},
        std::tuple{"--roll", args.roll_deg, &o.views.perturbation.roll_deg}}) {
    if (!std::isfinite(value) || std::abs(value) > 45.0)
      throw core::InputError(flag, "expected degrees in [-45, 45], got " + std::to_string(value));
    *out = value;
  }
  if (!args.shift.empty()) {
    std::istringstream in(args.shift);
    double d[3];
    char c1 = 0, c2 = 0;
    if (!(in >> d[0] >> c1 >> d[1] >> c2 >> d[2]) || c1 != ',' || c2 != ',' || (in >> extra) ||
        std::abs(d[0]) > 5.0 || std::abs(d[1]) > 5.0 || std::abs(d[2]) > 5.0)
      throw core::InputError(
          "--shift", "expected DX,DY,DZ in metres, each within 5 m, got '" + args.shift + "'");
    o.views.perturbation.dx = d[0], o.views.perturbation.dy = d[1], o.views.perturbation.dz = d[2];
  }
  auto parse = [](const std::string& text, const std::string& where) {
    try {
      return render::ParseDegradeSpec(text);
    } catch (const core::InputError& e) {
      throw core::InputError(where, e.problem());
    }
  };
  if (!args.degrade.empty()) {
    o.stage1 = o.stage2 = parse(args.degrade, "--degrade");
  } else {
    o.stage1 = parse(suite.degrade_stage1, suite.file + ": views.degrade_stage1");
    o.stage2 = parse(suite.degrade_stage2, suite.file + ": views.degrade_stage2");
  }
  if (!args.corruption.empty()) o.corruption = parse(args.corruption, "corruption");
  return o;
}

namespace {

// The scenarios' groups of version k (EvalOptions::metrics order); a
// two-stage version counts those with stage-2 scenes.
std::vector<metrics::TwoStageGroup> Groups(const std::vector<sim::ScenarioResult>& results,
                                           size_t k, metrics::MetricVersion metric) {
  const bool two_stage = metrics::VersionInfo(metric).two_stage;
  std::vector<metrics::TwoStageGroup> groups;
  for (const sim::ScenarioResult& r : results) {
    if (r.harness_failure || k >= r.groups.size()) continue;
    if (!two_stage || !r.groups[k].followups_now.empty()) groups.push_back(r.groups[k]);
  }
  return groups;
}

ordered_json RowJson(const metrics::MetricRow& row,
                     metrics::MetricVersion version = metrics::MetricVersion::kEpdms) {
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(version);
  ordered_json j;
  for (int k = 0; k < info.num_columns; ++k) {
    const metrics::VersionColumn& c = info.columns[static_cast<size_t>(k)];
    j[c.key] = row[c.slot];
  }
  return j;
}

std::string MetricSpec(const std::vector<metrics::MetricVersion>& versions) {
  std::string names;
  for (metrics::MetricVersion v : versions)
    names += (names.empty() ? "" : ", ") + std::string(metrics::VersionInfo(v).name);
  return names + " (docs/epdms.md)";
}

std::vector<metrics::MetricVersion> RunMetrics(const RunArgs& args) {
  const std::vector<metrics::MetricVersion> versions =
      metrics::ParseMetricVersions(args.metric, "--metric");
  for (metrics::MetricVersion v : versions) {
    if (args.mode == "closed-loop" && v != metrics::MetricVersion::kEpdms)
      throw core::InputError("--metric", std::string(metrics::VersionInfo(v).name) +
                                             " does not apply to closed loop: each plan is scored "
                                             "with navsim-v2-epdms, with no stages and no human "
                                             "filter choice");
  }
  return versions;
}

// One version's aggregate: stage_one, stage_two and combined, or stage_one
// only for a one-stage version; "epdms" is the version's score.
ordered_json VersionSummary(const std::vector<metrics::TwoStageGroup>& groups,
                            metrics::MetricVersion metric) {
  ordered_json j;
  if (groups.empty()) {
    j["epdms"] = nullptr;
  } else if (!metrics::VersionInfo(metric).two_stage) {
    const metrics::MetricRow one = metrics::AggregateStageOne(groups, metric);
    j["stage_one"] = RowJson(one, metric);
    j["epdms"] = one[metrics::Metric::kEpdms];
  } else {
    const metrics::TwoStageResult agg = metrics::AggregateTwoStage(groups);
    j["stage_one"] = RowJson(agg.stage_one);
    j["stage_two"] = RowJson(agg.stage_two);
    j["combined"] = RowJson(agg.combined);
    j["epdms"] = agg.combined[metrics::Metric::kEpdms];
  }
  return j;
}

}  // namespace

ordered_json SummaryJson(const std::vector<sim::ScenarioResult>& results,
                         const std::string& suite_name, const std::string& planner,
                         const std::vector<metrics::MetricVersion>& metrics) {
  ordered_json j;
  j["suite"] = suite_name;
  j["planner"] = planner;
  j["metric_spec"] = MetricSpec(metrics);
  j["scenarios"] = results.size();
  int scenes = 0, planner_failures = 0;
  ordered_json harness = ordered_json::array();
  for (const sim::ScenarioResult& r : results) {
    if (r.harness_failure) harness.push_back({{"scenario", r.scenario}, {"error", r.error}});
    for (const sim::SceneRow& row : r.rows) {
      if (row.metric != metrics.front()) continue;  // each scene once
      ++scenes;
      planner_failures += row.planner_failure;
    }
  }
  j["scenes"] = scenes;
  j["planner_failures"] = planner_failures;
  j["harness_failures"] = harness;
  // The first version at the top, as a single-version run has it; with
  // several, every version under "versions".
  j.update(VersionSummary(Groups(results, 0, metrics.front()), metrics.front()));
  if (metrics.size() > 1) {
    ordered_json all = ordered_json::array();
    for (size_t k = 0; k < metrics.size(); ++k) {
      ordered_json v = {{"metric", metrics::VersionInfo(metrics[k]).name}};
      v.update(VersionSummary(Groups(results, k, metrics[k]), metrics[k]));
      all.push_back(std::move(v));
    }
    j["versions"] = std::move(all);
  }
  return j;
}

std::string TableText(const std::vector<sim::ScenarioResult>& results, const std::string& planner,
                      const std::vector<metrics::MetricVersion>& metrics) {
  std::ostringstream os;
  for (size_t k = 0; k < metrics.size(); ++k) {
    const metrics::MetricVersionInfo& info = metrics::VersionInfo(metrics[k]);
    const auto groups = Groups(results, k, metrics[k]);
    if (metrics.size() > 1) os << info.name << "\n";
    os << TableHeader(planner, metrics[k]);
    if (groups.empty()) {
      os << "(no scenario evaluated)\n";
      continue;
    }
    if (!info.two_stage) {
      const metrics::MetricRow one = metrics::AggregateStageOne(groups, metrics[k]);
      const char* score = info.columns[static_cast<size_t>(info.num_columns - 1)].header;
      os << TableLine("  stage 1", one, false, metrics[k]);
      os << TableScoreLine(std::string("  ") + score, one[metrics::Metric::kEpdms], metrics[k]);
      os << "  (" << info.name << ": stage 1 only, no stage-2 weighting)\n";
      continue;
    }
    const metrics::TwoStageResult agg = metrics::AggregateTwoStage(groups);
    os << TableLine("  stage 1", agg.stage_one, false);
    os << TableLine("  stage 2", agg.stage_two, false);
    os << TableScoreLine("  EPDMS", agg.combined[metrics::Metric::kEpdms]);
  }
  return os.str();
}

namespace {

ordered_json Manifest(const RunArgs& args, const scenarios::Suite& suite,
                      const std::vector<scenarios::Scenario>& todo, const sim::EvalOptions& options,
                      const ordered_json& planner_config) {
  ordered_json manifest;
  manifest["harness_revision"] = HarnessRevision();
  manifest["metric_spec"] = MetricSpec(options.metrics);
  manifest["suite"] = {
      {"name", suite.name}, {"version", suite.version}, {"file", suite.file}, {"hash", suite.hash}};
  manifest["planner"] = {{"name", args.planner}};
  if (!planner_config.empty()) manifest["planner"]["config"] = planner_config;
  ordered_json seeds;
  for (const scenarios::Scenario& sc : todo) seeds[sc.name] = sc.seed;
  manifest["seeds"] = seeds;
  // The suite's tags, for per-tag comparisons (bench/results/compare.h).
  ordered_json tags = ordered_json::object();
  for (const scenarios::Scenario& sc : todo) tags[sc.name] = sc.tags;
  manifest["tags"] = tags;
  manifest["options"] = {{"mode", args.mode},
                         {"traffic", args.traffic},
                         {"human_filter", args.human_filter},
                         {"map_radius_m", options.map_radius_m},
                         {"perturbation",
                          {{"lateral_m", options.perturb_lateral_m},
                           {"longitudinal_m", options.perturb_longitudinal_m},
                           {"heading_rad", options.perturb_heading_rad},
                           {"speed_mps", options.perturb_speed_mps}}},
                         {"planner_budget_s", options.planner_budget_s}};
  // Written only when set, so that runs without it compare with older ones.
  if (options.planner_memory_mb > 0.0)
    manifest["options"]["planner_memory_mb"] = options.planner_memory_mb;
  manifest["options"]["jobs"] = args.jobs;
  manifest["options"]["scenarios"] = todo.size();
  return manifest;
}

ordered_json ClosedLoopSummary(const std::vector<sim::ClosedLoopResult>& results,
                               const std::string& suite_name, const std::string& planner,
                               metrics::MetricRow* mean_out, sim::DrivenOutcome* total_out) {
  ordered_json j;
  j["suite"] = suite_name;
  j["planner"] = planner;
  j["mode"] = "closed-loop";
  j["metric_spec"] = "navsim-v2-epdms (docs/epdms.md)";
  j["scenarios"] = results.size();
  metrics::MetricRow mean;
  int plans = 0, failures = 0, collided = 0, evaluated = 0;
  sim::DrivenOutcome total;
  double completion = 0.0;
  std::vector<metrics::ClsScores> scenario_cls;
  ordered_json harness = ordered_json::array();
  for (const sim::ClosedLoopResult& r : results) {
    if (r.harness_failure) {
      harness.push_back({{"scenario", r.scenario}, {"error", r.error}});
      continue;
    }
    ++evaluated;
    for (const sim::SceneRow& row : r.rows) {
      const metrics::MetricRow m = metrics::ToRow(row.scores.ec ? row.scores : [&] {
        metrics::MetricScores c = row.scores;
        c.ec = 1.0;  // the first plan has no predecessor: EC counted as passed in the mean
        return c;
      }());
      for (int k = 0; k < metrics::MetricRow::kSize; ++k) mean[k] += m[k];
      ++plans;
      failures += row.planner_failure;
    }
    total.at_fault_collision_windows += r.outcome.at_fault_collision_windows;
    collided += r.outcome.at_fault_collision_windows > 0;
    total.off_road_s += r.outcome.off_road_s;
    total.red_light_windows += r.outcome.red_light_windows;
    completion += r.outcome.route_completion;
    scenario_cls.push_back(r.outcome.cls);
  }
  // CLS: the mean over scenarios of each part and of the score (nuPlan's
  // suite score is the mean of the scenario scores).
  for (const auto& [key, field] : kClsFields) {
    double sum = 0.0;
    for (const metrics::ClsScores& c : scenario_cls) sum += c.*field;
    total.cls.*field = scenario_cls.empty() ? 0.0 : sum / scenario_cls.size();
  }
  if (plans > 0)
    for (int k = 0; k < metrics::MetricRow::kSize; ++k) mean[k] /= plans;
  total.route_completion = evaluated ? completion / evaluated : 0.0;
  j["plans"] = plans;
  j["planner_failures"] = failures;
  j["harness_failures"] = harness;
  j["mean_over_plans"] = RowJson(mean);
  j["epdms"] = plans ? ordered_json(mean[metrics::Metric::kEpdms]) : ordered_json(nullptr);
  j["driven"] = {{"scenarios_with_at_fault_collision", collided},
                 {"at_fault_collision_windows", total.at_fault_collision_windows},
                 {"off_road_s", total.off_road_s},
                 {"red_light_windows", total.red_light_windows},
                 {"mean_route_completion", total.route_completion},
                 {"cls", evaluated ? ClsJson(total.cls) : ordered_json(nullptr)}};
  ordered_json per = ordered_json::array();
  for (const sim::ClosedLoopResult& r : results) {
    if (r.harness_failure) continue;
    const sim::DrivenOutcome& o = r.outcome;
    per.push_back({{"scenario", r.scenario},
                   {"at_fault_collision_windows", o.at_fault_collision_windows},
                   {"off_road_s", o.off_road_s},
                   {"red_light_windows", o.red_light_windows},
                   {"route_completion", o.route_completion},
                   {"cls", ClsJson(o.cls)}});
  }
  j["driven_per_scenario"] = per;
  if (mean_out) *mean_out = mean;
  if (total_out) *total_out = total;
  return j;
}

}  // namespace

namespace {

// Where the time of a run went, summed over its scenarios.
struct Totals {
  double sim_s = 0, planner_s = 0, metrics_s = 0, render_s = 0, simulated_s = 0, wall_s = 0;
  double drive_wall_s = 0;
  int harness = 0;
};

// The workers' results in scenario order; a crashed worker becomes a
// harness failure of its scenario.
template <typename Result>
std::vector<Result> Collect(const std::vector<std::string>& names,
                            const std::vector<std::string>& texts,
                            const std::vector<std::string>& crash,
                            Result (*parse)(const std::string&), Totals* t) {
  std::vector<Result> results;
  for (size_t i = 0; i < names.size(); ++i) {
    Result r;
    if (crash[i].empty()) {
      r = parse(texts[i]);
    } else {
      r.scenario = names[i];
      r.harness_failure = true;
      r.error = crash[i];
    }
    t->sim_s += r.sim_s;
    t->planner_s += r.planner_s;
    t->metrics_s += r.metrics_s;
    t->render_s += r.render_s;
    if constexpr (requires { r.simulated_s; }) {
      t->simulated_s += r.simulated_s;
      t->wall_s += r.wall_s;
      t->drive_wall_s += r.drive_wall_s;
    }
    t->harness += r.harness_failure;
    results.push_back(std::move(r));
  }
  return results;
}

std::vector<std::string> SplitList(const std::string& list) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(list);
  while (std::getline(in, item, ',')) out.push_back(item);
  if (out.empty()) out.push_back("");
  return out;
}

// One planner configuration and view setting of a run: a run of several
// (`--planner a,b`, `--checkpoint A,B`, a sweep's settings) evaluates each
// on the same warmed-up simulator.
struct Entry {
  std::string label;  // its folder's name when there are several
  std::string planner;
  PlannerArgs args;
  BuiltPlanner built;
  render::SensorOptions views;
  int setting = 0;           // which of the run's view settings
  bool rig_changed = false;  // views differ from the unperturbed, undegraded rig
  bool cameras = false, back = false;
  std::shared_ptr<render::SensorRig> rig;  // when the planner needs cameras
  fs::path dir;
};

// One folder per entry: --out itself for one, --out/<label> for several.
fs::path EntryFolder(const std::string& out_dir, bool several, const std::string& suite,
                     const std::string& label, const std::string& mode) {
  if (out_dir.empty()) return fs::path("results") / (suite + "_" + label + "_" + mode);
  return several ? fs::path(out_dir) / label : fs::path(out_dir);
}

std::vector<Entry> Entries(const RunArgs& args, const scenarios::Suite& suite) {
  const std::vector<std::string> planners = SplitList(args.planner);
  const std::vector<std::string> checkpoints = SplitList(args.planner_args.checkpoint);
  if (planners.size() > 1 && checkpoints.size() > 1)
    throw core::InputError(
        "--checkpoint", "several checkpoints go with one planner, not with '" + args.planner + "'");
  std::vector<std::pair<std::string, ViewArgs>> settings = args.view_settings;
  if (settings.empty()) settings.push_back({"", args.views});
  std::vector<Entry> entries;
  for (size_t si = 0; si < settings.size(); ++si)
    for (const std::string& name : planners)
      for (const std::string& ckpt : checkpoints) {
        const auto& [setting, view_args] = settings[si];
        Entry e;
        e.planner = name;
        e.setting = static_cast<int>(si);
        e.views = SensorOptionsFor(view_args, suite);
        e.rig_changed = !e.views.views.perturbation.identity() || !view_args.degrade.empty() ||
                        !view_args.corruption.empty();
        e.args = args.planner_args;
        e.args.checkpoint = ckpt;
        e.args.view_width = e.views.views.width;
        e.args.view_height = e.views.views.height;
        e.args.call_deadline_s = args.planner_budget_s;
        e.label = name;
        if (checkpoints.size() > 1) {
          std::string stem = fs::path(ckpt).lexically_normal().filename().string();
          if (stem.empty())
            stem = fs::path(ckpt).lexically_normal().parent_path().filename().string();
          e.label = name + "-" + stem;
        }
        if (settings.size() > 1)
          e.label =
              planners.size() > 1 || checkpoints.size() > 1 ? e.label + "_" + setting : setting;
        for (const Entry& other : entries)
          if (other.label == e.label)
            throw core::InputError(checkpoints.size() > 1 ? "--checkpoint" : "--planner",
                                   "'" + e.label + "' is given twice");
        // Built once up front: an unknown name fails before any work, and the
        // manifest records its configuration.
        e.built = BuildPlanner(name, e.args);
        const planner::Planner* probe = e.built.planner.get();
        if (args.mode == "closed-loop" && !probe->drives_closed_loop())
          throw core::InputError("--planner", "planner '" + name + "' cannot drive closed loop: " +
                                                  probe->closed_loop_refusal());
        e.cameras = probe->needs_cameras();
        e.back = probe->needs_back_view();
        e.views.back = e.back;
        entries.push_back(std::move(e));
      }
  return entries;
}

// The results of one entry: its folder, its table and its store record.
// Entry e's manifest (what its results depend on and how they were made).
ordered_json EntryManifest(const RunArgs& args, const Entry& e, const scenarios::Suite& suite,
                           const std::vector<scenarios::Scenario>& todo,
                           const sim::EvalOptions& options) {
  RunArgs entry_args = args;
  entry_args.planner = e.planner;
  ordered_json manifest = Manifest(entry_args, suite, todo, options, e.built.Config());
  const render::SensorOptions& sensor_options = e.views;
  const render::ViewOptions& v = sensor_options.views;
  manifest["views"] = {{"rendered", e.cameras},
                       {"rig", "navsim-8 (sim/render/camera_rig.h)"},
                       {"size", {v.width, v.height}},
                       {"back_view", sensor_options.back},
                       {"supersample", v.supersample},
                       {"rotation_deg", v.perturbation.yaw_deg},
                       {"pitch_deg", v.perturbation.pitch_deg},
                       {"roll_deg", v.perturbation.roll_deg},
                       {"shift_m", {v.perturbation.dx, v.perturbation.dy, v.perturbation.dz}},
                       {"degrade_stage1", sensor_options.stage1.ToString()},
                       {"degrade_stage2", sensor_options.stage2.ToString()},
                       {"bev",
                        {{"size_px", sensor_options.bev.size_px},
                         {"resolution_m", sensor_options.bev.resolution_m}}}};
  // Only where set, so that manifests without one read as before.
  if (!sensor_options.corruption.empty())
    manifest["views"]["corruption"] = sensor_options.corruption.ToString();
  return manifest;
}

// What an interrupted run must share with the command that resumes it:
// every entry's manifest but the job count, and its folder.
// The file that exists while scenario i's worker is inside a plan call.
std::string PlanningMarker(const fs::path& work, size_t i) {
  return (work / ("planning_" + std::to_string(i))).string();
}

ordered_json ResumeKey(const RunArgs& args, const std::vector<Entry>& entries,
                       const scenarios::Suite& suite, const std::vector<scenarios::Scenario>& todo,
                       const sim::EvalOptions& options) {
  ordered_json key = ordered_json::array();
  for (const Entry& e : entries) {
    ordered_json m = EntryManifest(args, e, suite, todo, options);
    m["options"].erase("jobs");
    key.push_back({{"folder", e.dir.string()}, {"manifest", m}});
  }
  return key;
}

// The results of the scenarios `names` (suite order) from the workers'
// texts (a crashed worker: its `crash` message): the run folder's scenes,
// plans and summary, the table printed to `out`, and where the time went.
void AssembleResults(bool closed, const std::vector<std::string>& names,
                     const std::vector<std::string>& texts, const std::vector<std::string>& crash,
                     const std::string& suite_name, const std::string& planner,
                     const std::vector<metrics::MetricVersion>& metrics, results::RunFolder& run,
                     Totals& totals, std::ostream& out) {
  const auto add_rows = [&run](const auto& result) {
    run.scenes.insert(run.scenes.end(), result.rows.begin(), result.rows.end());
    run.plans.insert(run.plans.end(), result.plans.begin(), result.plans.end());
  };
  if (!closed) {
    const std::vector<sim::ScenarioResult> results =
        Collect(names, texts, crash, ScenarioResultFromJson, &totals);
    for (const sim::ScenarioResult& r : results) add_rows(r);
    run.summary = SummaryJson(results, suite_name, planner, metrics);
    out << TableText(results, planner, metrics);
  } else {
    const std::vector<sim::ClosedLoopResult> results =
        Collect(names, texts, crash, ClosedLoopResultFromJson, &totals);
    for (const sim::ClosedLoopResult& r : results) add_rows(r);
    metrics::MetricRow mean;
    sim::DrivenOutcome total;
    run.summary = ClosedLoopSummary(results, suite_name, planner, &mean, &total);
    out << TableHeader(planner) << TableLine("  per plan", mean, true);
    out << std::fixed << "  driven: " << total.at_fault_collision_windows
        << " at-fault collision windows, " << std::setprecision(1) << total.off_road_s
        << " s off road, " << total.red_light_windows << " red-light windows, route completion "
        << std::setprecision(3) << total.route_completion << ", CLS " << total.cls.score << "\n";
  }
}

ordered_json TimingJson(const Totals& t, bool closed, double run_s, const std::string& started_at) {
  ordered_json timing = {{"sim_s", t.sim_s},
                         {"planner_s", t.planner_s},
                         {"metrics_s", t.metrics_s},
                         {"render_s", t.render_s}};
  if (closed) {
    timing["simulated_s"] = t.simulated_s;
    timing["wall_s"] = t.wall_s;
    timing["real_time_factor"] = t.wall_s > 0 ? t.simulated_s / t.wall_s : 0.0;
    // Without opening the world and the expert's reference drive.
    timing["drive_wall_s"] = t.drive_wall_s;
    timing["driven_real_time_factor"] = t.drive_wall_s > 0 ? t.simulated_s / t.drive_wall_s : 0.0;
  }
  timing["run_wall_s"] = run_s;
  timing["started_at"] = started_at;
  return timing;
}

std::vector<std::string> Names(const std::vector<scenarios::Scenario>& todo) {
  std::vector<std::string> names;
  for (const scenarios::Scenario& s : todo) names.push_back(s.name);
  return names;
}

// A shard's record for `gtrs-bench merge` (kShardFile): the whole run's
// manifest (every scenario's seed and tags, its options), the whole run's
// scenarios in order, and the raw worker results of this shard's.
void WriteShardRecord(const RunArgs& args, const ShardSpec& shard, const Entry& e,
                      const scenarios::Suite& suite, const std::vector<scenarios::Scenario>& full,
                      const std::vector<scenarios::Scenario>& todo, const sim::EvalOptions& options,
                      const std::vector<std::string>& texts, const std::vector<std::string>& crash,
                      const Totals& totals, double run_s, const std::string& started_at) {
  ordered_json results = ordered_json::array();
  for (size_t i = 0, at = 0; i < full.size() && at < todo.size(); ++i) {
    if (full[i].name != todo[at].name) continue;
    results.push_back(
        {{"index", i}, {"scenario", full[i].name}, {"text", texts[at]}, {"crash", crash[at]}});
    ++at;
  }
  ordered_json j;
  j["format"] = kShardFormat;
  j["shard"] = shard.index;
  j["shards"] = shard.count;
  j["mode"] = args.mode;
  j["metric"] = args.metric;
  j["planner"] = e.planner;
  j["manifest"] = EntryManifest(args, e, suite, full, options);
  j["scenarios"] = Names(full);
  j["results"] = std::move(results);
  j["timing"] = TimingJson(totals, args.mode == "closed-loop", run_s, started_at);
  WriteFile((e.dir / kShardFile).string(), j.dump(1) + "\n");
}

void PrintTiming(std::ostream& out, const Totals& totals, double run_s, size_t scenes, int jobs,
                 bool closed, bool cameras) {
  const double busy = totals.sim_s + totals.planner_s + totals.metrics_s + totals.render_s;
  out << std::fixed << std::setprecision(1) << "time: " << run_s << " s wall on " << jobs
      << " job(s), " << std::setprecision(2) << (run_s > 0 ? scenes / run_s : 0.0) << " scenes/s";
  if (closed)
    out << ", real-time factor " << (totals.wall_s > 0 ? totals.simulated_s / totals.wall_s : 0.0)
        << " per job ("
        << (totals.drive_wall_s > 0 ? totals.simulated_s / totals.drive_wall_s : 0.0)
        << " driving alone)";
  if (busy > 0)
    out << std::setprecision(0) << "; sim " << 100 * totals.sim_s / busy << "%, planner "
        << 100 * totals.planner_s / busy << "%, metrics " << 100 * totals.metrics_s / busy << "%";
  if (busy > 0 && cameras) out << ", rendering " << 100 * totals.render_s / busy << "%";
  out << "\n";
}

void FinishEntry(const RunArgs& args, const ShardSpec& shard, const Entry& e,
                 const scenarios::Suite& suite, const std::vector<scenarios::Scenario>& full,
                 const std::vector<scenarios::Scenario>& todo, const sim::EvalOptions& options,
                 const std::vector<std::string>& texts, const std::vector<std::string>& crash,
                 const std::string& started_at, double run_s, std::ostream& out) {
  const bool closed = args.mode == "closed-loop";
  Totals totals;
  results::RunFolder run;
  AssembleResults(closed, Names(todo), texts, crash, suite.name, e.planner, options.metrics, run,
                  totals, out);
  run.manifest = EntryManifest(args, e, suite, todo, options);
  if (shard.count > 1) run.manifest["shard"] = {{"index", shard.index}, {"count", shard.count}};
  run.timing = TimingJson(totals, closed, run_s, started_at);
  results::WriteRunFolder(e.dir.string(), run);
  if (shard.count > 1)
    WriteShardRecord(args, shard, e, suite, full, todo, options, texts, crash, totals, run_s,
                     started_at);
  std::string run_id;
  // A shard's folder holds part of a run: the store records the merged one.
  if (!args.db.empty() && shard.count == 1)
    run_id = results::ResultsStore(args.db).Record(run, e.dir.string());
  PrintTiming(out, totals, run_s, run.scenes.size(), args.jobs, closed, e.cameras);
  out << todo.size() << " scenarios, " << totals.harness << " harness failures; results in "
      << e.dir.string() << "\n";
  if (shard.count > 1)
    out << "shard " << shard.index << " of " << shard.count << " (of " << full.size()
        << " scenarios): join the shards with gtrs-bench merge\n";
  if (!run_id.empty()) out << "recorded as run " << run_id << " in " << args.db << "\n";
}

}  // namespace

ShardSpec ParseShard(const std::string& spec) {
  if (spec.empty()) return {};
  const auto bad = [&] {
    return core::InputError(
        "--shard", "expected I/N with 0 <= I < N (shards count from 0), got '" + spec + "'");
  };
  const size_t slash = spec.find('/');
  if (slash == std::string::npos) throw bad();
  ShardSpec s;
  try {
    size_t a = 0, b = 0;
    s.index = std::stoi(spec.substr(0, slash), &a);
    s.count = std::stoi(spec.substr(slash + 1), &b);
    if (a != slash || b != spec.size() - slash - 1) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count) throw bad();
  return s;
}

int ShardOf(const std::string& scenario, int count) {
  core::Require(count >= 1, "shard", "the shard count must be at least 1");
  const std::string hex = core::Sha256Hex(scenario);
  return static_cast<int>(std::stoull(hex.substr(0, 16), nullptr, 16) %
                          static_cast<uint64_t>(count));
}

namespace {

// Every field `merge` reads, with its type; otherwise a core::InputError
// naming the file and the field (a damaged or hand-edited shard.json).
void CheckShardRecord(const std::string& path) {
  const nlohmann::json doc = core::ReadJsonFile(path, "shard record");
  const core::JsonField r(doc, path);
  const auto object = [](const core::JsonField& f) {
    if (!f.value().is_object()) f.Fail("must be an object");
  };
  object(r);
  if (r["format"].String() != kShardFormat)
    r["format"].Fail(std::string("expected ") + kShardFormat);
  r["shard"].Int();
  if (r["shards"].Int() < 1) r["shards"].Fail("must be at least 1");
  for (const char* k : {"mode", "metric", "planner"}) r[k].String();
  object(r["manifest"]);
  r["manifest"]["suite"]["name"].String();
  object(r["manifest"]["options"]);
  for (const core::JsonField& name : r["scenarios"].Array()) name.String();
  for (const core::JsonField& result : r["results"].Array()) {
    result["index"].Int64();
    for (const char* k : {"scenario", "text", "crash"}) result[k].String();
  }
  object(r["timing"]);
}

}  // namespace

void MergeShards(const std::vector<std::string>& dirs, const std::string& out_dir,
                 const std::string& db, std::ostream& out) {
  core::Require(!dirs.empty(), "merge", "no shard folders given");
  core::Require(!out_dir.empty(), "--out", "the merged run needs a folder");
  std::vector<ordered_json> shards;
  for (const std::string& d : dirs) {
    const std::string path = (fs::path(d) / kShardFile).string();
    core::Require(
        fs::is_regular_file(path), d,
        "is not a shard folder (no " + std::string(kShardFile) + "; run with --shard I/N)");
    CheckShardRecord(path);
    shards.push_back(ordered_json::parse(ReadFile(path)));
  }
  // One run: the same whole-run manifest (suite, planner, options, seeds,
  // revision) but for the job count, and the same shard count.
  const auto key = [](ordered_json j) {
    ordered_json k = {{"manifest", j["manifest"]}, {"shards", j["shards"]}};
    k["manifest"]["options"].erase("jobs");
    return k;
  };
  const ordered_json first = key(shards[0]);
  const int count = shards[0]["shards"].get<int>();
  std::vector<std::string> by_index(static_cast<size_t>(count));
  for (size_t k = 0; k < shards.size(); ++k) {
    const ordered_json other = key(shards[k]);
    if (other != first) {
      std::vector<core::JsonDifference<ordered_json>> diff;
      core::JsonDifferences(first, other, "", true, {}, &diff);
      std::string list;
      for (size_t i = 0; i < diff.size() && i < 6; ++i) list += (i ? ", " : "") + diff[i].path;
      throw core::InputError(
          dirs[k], "is a shard of another run than " + dirs[0] + " (they differ in " + list + ")");
    }
    const int index = shards[k]["shard"].get<int>();
    core::Require(index >= 0 && index < count, dirs[k], "has no valid shard index");
    std::string& seen = by_index[static_cast<size_t>(index)];
    core::Require(seen.empty(), dirs[k],
                  "is shard " + std::to_string(index) + " of " + std::to_string(count) +
                      ", which " + seen + " is too");
    seen = dirs[k];
  }
  for (int i = 0; i < count; ++i)
    core::Require(!by_index[static_cast<size_t>(i)].empty(), "merge",
                  "shard " + std::to_string(i) + " of " + std::to_string(count) +
                      " is missing (give every shard's folder)");
  const std::vector<std::string> names = shards[0]["scenarios"].get<std::vector<std::string>>();
  std::vector<std::string> texts(names.size()), crash(names.size());
  std::vector<bool> have(names.size(), false);
  for (size_t k = 0; k < shards.size(); ++k)
    for (const auto& r : shards[k]["results"]) {
      const size_t i = r["index"].get<size_t>();
      core::Require(i < names.size() && r["scenario"] == names[i] && !have[i], dirs[k],
                    "holds a result the run does not expect, or one another shard holds");
      texts[i] = r["text"].get<std::string>();
      crash[i] = r["crash"].get<std::string>();
      have[i] = true;
    }
  for (size_t i = 0; i < names.size(); ++i)
    core::Require(have[i], "merge", "no shard holds scenario " + names[i]);

  const ordered_json& m = shards[0]["manifest"];
  const std::string mode = shards[0]["mode"].get<std::string>();
  const bool closed = mode == "closed-loop";
  Totals totals;
  results::RunFolder run;
  AssembleResults(closed, names, texts, crash, m["suite"]["name"].get<std::string>(),
                  shards[0]["planner"].get<std::string>(),
                  metrics::ParseMetricVersions(shards[0]["metric"].get<std::string>(), "metric"),
                  run, totals, out);
  run.manifest = m;
  run.manifest["merged_shards"] = count;
  double run_s = 0.0;
  std::string started_at = shards[0]["timing"].value("started_at", "");
  for (const ordered_json& j : shards) {
    run_s = std::max(run_s, j["timing"].value("run_wall_s", 0.0));
    started_at = std::min(started_at, j["timing"].value("started_at", started_at));
  }
  run.timing = TimingJson(totals, closed, run_s, started_at);
  run.timing["shards"] = count;
  results::WriteRunFolder(out_dir, run);
  out << "merged " << count << " shards (" << names.size() << " scenarios, " << totals.harness
      << " harness failures); results in " << out_dir << "\n";
  if (!db.empty())
    out << "recorded as run " << results::ResultsStore(db).Record(run, out_dir) << " in " << db
        << "\n";
}

void AddMergeCommand(CLI::App& app) {
  struct MergeArgs {
    std::vector<std::string> dirs;
    std::string out, db = results::kDefaultStore;
  };
  auto a = std::make_shared<MergeArgs>();
  CLI::App* cmd = app.add_subcommand("merge", Describe("merge"));
  cmd->add_option("shards", a->dirs,
                  "The shard folders of one run (run --shard I/N) or of one dataset (collect "
                  "--shard I/N)")
      ->required();
  cmd->add_option("--out", a->out, "Folder of the merged run")->required();
  cmd->add_option("--db", a->db, "Results store to record the merged run in")
      ->capture_default_str();
  cmd->add_flag_callback(
      "--no-db", [a] { a->db.clear(); }, "Do not record the merged run");
  cmd->callback([a] {
    // A dataset's shards hold dataset.json and no run record.
    const fs::path first(a->dirs.front());
    if (fs::exists(first / "dataset.json") && !fs::exists(first / kShardFile))
      MergeDatasetShards(a->dirs, a->out, std::cout);
    else
      MergeShards(a->dirs, a->out, a->db, std::cout);
  });
}

RunArgs ResolveOpenLoop(RunArgs args) {
  if (args.mode != "open-loop") return args;
  if (args.metric != "navsim-v2-epdms" && args.metric != "navsim-v2-epdms-one-stage")
    throw core::InputError(
        "--metric", "open-loop scores with navsim-v2-epdms-one-stage, not '" + args.metric + "'");
  args.mode = "two-stage";
  args.traffic = "log-replay";
  args.metric = "navsim-v2-epdms-one-stage";
  return args;
}

std::vector<std::string> EntryFolders(const RunArgs& given, const scenarios::Suite& suite) {
  const RunArgs args = ResolveOpenLoop(given);
  const std::vector<Entry> entries = Entries(args, suite);
  std::vector<std::string> out;
  for (const Entry& e : entries)
    out.push_back(
        EntryFolder(args.out_dir, entries.size() > 1, suite.name, e.label, given.mode).string());
  return out;
}

std::string RunSuite(const RunArgs& given, const scenarios::Suite& suite,
                     const sim::WorldFactory& factory, std::ostream& out, std::ostream& progress,
                     std::vector<std::string>* folders) {
  const RunArgs args = ResolveOpenLoop(given);
  if (args.mode != "two-stage" && args.mode != "closed-loop")
    throw core::InputError(
        "--mode", "unknown mode '" + args.mode + "' (two-stage, closed-loop or open-loop)");
  if (args.traffic != "reactive" && args.traffic != "log-replay")
    throw core::InputError("--traffic",
                           "unknown traffic mode '" + args.traffic + "' (reactive or log-replay)");
  if (args.mode == "closed-loop" && args.traffic != "reactive")
    throw core::InputError("--traffic", "closed-loop driving is always reactive");
  if (args.jobs < 1)
    throw core::InputError("--jobs", "must be at least 1, got " + std::to_string(args.jobs));
  if (!(args.planner_budget_s > 0.0) || !std::isfinite(args.planner_budget_s))
    throw core::InputError("--planner-budget-s", "must be a positive number of seconds, got " +
                                                     FormatNumber(args.planner_budget_s));
  if (!(args.planner_memory_mb >= 0.0) || !std::isfinite(args.planner_memory_mb))
    throw core::InputError(
        "--planner-memory-mb",
        "must be 0 (no limit) or a positive number, got " + FormatNumber(args.planner_memory_mb));
  if (!args.diagnostics_dir.empty() && args.mode != "closed-loop")
    throw core::InputError("--diagnostics",
                           "per-plan diagnostics are written for --mode closed-loop only");
  const std::vector<metrics::MetricVersion> metrics = RunMetrics(args);
  std::vector<Entry> entries = Entries(args, suite);
  const bool several = entries.size() > 1;
  if (several && !args.diagnostics_dir.empty())
    throw core::InputError("--diagnostics", "written for a run of one planner");
  for (const Entry& e : entries)
    if (!e.cameras && e.rig_changed)
      progress << "gtrs-bench: note: planner " << e.planner
               << " uses no cameras; the rig and degradation options change nothing\n";
  std::vector<scenarios::Scenario> todo = suite.scenarios;
  if (args.limit > 0 && static_cast<size_t>(args.limit) < todo.size()) todo.resize(args.limit);
  // --shard: this shard's scenarios of the whole run's (`full`).
  const ShardSpec shard = ParseShard(args.shard);
  const std::vector<scenarios::Scenario> full = todo;
  if (shard.count > 1) {
    std::erase_if(todo, [&](const scenarios::Scenario& s) {
      return ShardOf(s.name, shard.count) != shard.index;
    });
  }

  const fs::path out_dir(args.out_dir);
  for (Entry& e : entries)
    e.dir = EntryFolder(args.out_dir, several, suite.name, e.label, given.mode);
  const fs::path work =
      (several && !args.out_dir.empty() ? out_dir : entries.front().dir) / ".work";

  sim::EvalOptions options;
  options.reactive = args.traffic == "reactive";
  options.human_filter = args.human_filter;
  options.planner_budget_s = args.planner_budget_s;
  options.planner_memory_mb = args.planner_memory_mb;
  options.planner_grace_s = args.planner_grace_s;
  options.metrics = metrics;
  options.diagnostics_dir = args.diagnostics_dir;
  // Each finished scenario's result stays in `work` until the run is
  // written: the same command on the same folder after an interruption
  // goes on from there; another command is refused, naming what differs.
  const fs::path key_file = work / "run.json";
  const ordered_json key = ResumeKey(args, entries, suite, todo, options);
  bool resume = false;
  if (fs::is_regular_file(key_file)) {
    ordered_json old;
    try {
      old = ordered_json::parse(ReadFile(key_file));
    } catch (const std::exception&) {
      old = nullptr;
    }
    if (old != key) {
      std::vector<core::JsonDifference<ordered_json>> diff;
      core::JsonDifferences(old, key, "", true, {}, &diff);
      std::string list;
      for (size_t k = 0; k < diff.size() && k < 6; ++k)
        list += (k ? ", " : "") + (diff[k].path.empty() ? "everything" : diff[k].path);
      throw core::InputError(work.parent_path().string(),
                             "holds an interrupted run of another command (it differs in " + list +
                                 "); remove " + work.string() +
                                 " to start afresh, or choose another --out");
    }
    resume = true;
  } else {
    std::error_code ignored;        // (CreateFolders says what is wrong with the folder)
    fs::remove_all(work, ignored);  // a folder without its key is no run to go on with
    core::CreateFolders(work.string());
    WriteFile(key_file, key.dump(1) + "\n");
  }
  const bool closed = args.mode == "closed-loop";
  const auto t_start = std::chrono::steady_clock::now();
  const std::string started_at = results::UtcTimestamp();
  // One renderer per view setting, warmed up here so that every worker and
  // every rollout it forks inherits a context with compiled GL pipelines (a
  // fresh one costs ~80 ms).
  for (size_t k = 0; k < entries.size(); ++k) {
    Entry& e = entries[k];
    if (!e.cameras) continue;
    for (size_t j = 0; j < k && !e.rig; ++j)
      if (entries[j].rig && entries[j].setting == e.setting && entries[j].back == e.back)
        e.rig = entries[j].rig;
    if (!e.rig) {
      e.rig = std::make_shared<render::SensorRig>(e.views);
      e.rig->Render(core::Scene{}, false);
    }
  }
  // Evaluates entry e on scenario i with worlds from `open_world`.
  auto evaluate = [&](size_t i, const Entry& e, const sim::WorldFactory& open_world) {
    sim::EvalOptions o = options;
    o.scratch_dir = (work / ("scratch_" + std::to_string(i))).string();
    o.planning_marker = PlanningMarker(work, i);
    std::unique_ptr<planner::Planner> p = MakePlanner(e.planner, e.args);
    if (e.cameras)
      o.cameras = [rig = e.rig](const core::Scene& scene, bool synthetic) {
        return rig->Render(scene, synthetic);
      };
    return closed ? ClosedLoopResultToJson(sim::RunClosedLoop(todo[i], open_world, *p, o))
                  : ScenarioResultToJson(sim::RunTwoStage(todo[i], open_world, *p, o));
  };
  auto task = [&](size_t i) -> std::string {
    if (!several) return evaluate(i, entries.front(), factory);
    // The warm-up once (SUMO stepped to the handover), then each entry in
    // a forked child that starts from exactly that state: its results are
    // those of a run of its own. A failed warm-up fails every entry alike.
    std::unique_ptr<sim::World> warm;
    std::exception_ptr failed;
    try {
      warm = sim::OpenBeforeT0(todo[i], factory);
    } catch (...) {
      failed = std::current_exception();
    }
    const sim::WorldFactory forked = [&](const scenarios::Scenario&) {
      if (failed) std::rethrow_exception(failed);
      return std::move(warm);
    };
    ordered_json each = ordered_json::array();
    for (size_t k = 0; k < entries.size(); ++k) {
      const core::ChildResult r =
          core::RunChild(work / ("entry_" + std::to_string(i) + "_" + std::to_string(k)),
                         [&] { return evaluate(i, entries[k], forked); });
      each.push_back({{"ok", r.ok}, {"text", r.text}, {"error", r.error}});
    }
    return each.dump();
  };
  std::vector<std::string> crash;
  size_t kept = 0;
  const std::vector<std::string> texts =
      RunWorkers(todo.size(), args.jobs, work, task, args.progress, out, progress, &crash, &kept,
                 [&todo](size_t i) { return "scenario " + todo[i].name; },
                 {[&work](size_t i) { return PlanningMarker(work, i); },
                  args.planner_budget_s + args.planner_grace_s});
  if (resume)
    out << "resumed an interrupted run: kept " << kept << " of " << todo.size()
        << " finished scenarios\n";
  const double run_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  for (size_t k = 0; k < entries.size(); ++k) {
    std::vector<std::string> t = texts, c = crash;
    if (several) {
      for (size_t i = 0; i < todo.size(); ++i) {
        if (!c[i].empty()) continue;  // the worker itself failed
        const ordered_json each = ordered_json::parse(texts[i]);
        t[i] = each[k]["text"].get<std::string>();
        if (!each[k]["ok"].get<bool>()) c[i] = each[k]["error"].get<std::string>();
      }
      out << (k ? "\n" : "") << "== " << entries[k].label << "\n";
    }
    FinishEntry(args, shard, entries[k], suite, full, todo, options, t, c, started_at, run_s, out);
  }
  // The journal goes only once every result is written: a run that fails
  // writing them (a full disk) goes on from it.
  fs::remove_all(work);
  if (folders)
    for (const Entry& e : entries) folders->push_back(e.dir.string());
  return several && !args.out_dir.empty() ? out_dir.string() : entries.front().dir.string();
}

void AddPlannerLimitOptions(CLI::App& cmd, RunArgs& args) {
  cmd.add_option("--planner-budget-s", args.planner_budget_s,
                 "Seconds a plan may take; a slower one is a planner failure, and a two-stage "
                 "rollout's planner still running 30 s after it is killed")
      ->capture_default_str();
  cmd.add_option("--planner-memory-mb", args.planner_memory_mb,
                 "MiB of address space a planner call may add (0: no limit); a planner over it "
                 "fails its scene")
      ->capture_default_str();
}

// The camera-view flags `run` and `render` share.
void AddViewOptions(CLI::App& cmd, ViewArgs& v) {
  cmd.add_option("--rotation", v.rotation_deg,
                 "Turn the camera rig by DEG about the vertical axis (positive: left)");
  cmd.add_option("--pitch", v.pitch_deg, "Tilt the rig by DEG (positive: up)");
  cmd.add_option("--roll", v.roll_deg, "Roll the rig by DEG (positive: left side up)");
  cmd.add_option("--shift", v.shift,
                 "Move the rig by DX,DY,DZ metres (ego frame: forward, left, up)");
  cmd.add_option(
      "--degrade", v.degrade,
      "Degradation spec for every scene's views, e.g. 'gauss:sigma=2,jpeg:quality=30,seed=1' "
      "(default: the suite's per-stage specs; sim/render/degrade.h)");
  cmd.add_option("--corruption", v.corruption,
                 "Degradation spec applied after each stage's own, with its own seed (one setting "
                 "of a corruption benchmark: scenarios/corruptions/)");
  cmd.add_option("--view-size", v.view_size, "Stitched view size WIDTHxHEIGHT")
      ->capture_default_str();
}

void AddLearnedPlannerOptions(CLI::App& cmd, PlannerArgs& a) {
  cmd.add_option("--members", a.members,
                 "gtrs-e: the member checkpoints, comma-separated (training folders or "
                 "TorchScript files)")
      ->delimiter(',');
  cmd.add_option("--member-weights", a.member_weights,
                 "gtrs-e: one weight per member, comma-separated (default: equal)")
      ->delimiter(',');
  cmd.add_option("--generator", a.generator,
                 "gtrs-dp-random, gtrs-dense: a diffusion-policy generator folder (a "
                 "`gtrs-bench train` of kind gtrs-dp); gtrs-dense scores its proposals with "
                 "the vocabulary (V_dp + V_L)");
  cmd.add_option("--proposals", a.proposals,
                 "gtrs-dp-random, gtrs-dense: the generator's proposals per scene")
      ->capture_default_str();
  cmd.add_option("--vocab", a.vocab,
                 "gtrs-dense, gtrs-e, random-vocab: the candidate vocabulary (V_L); gtrs-dense "
                 "with --generator: 'none' scores the proposals alone (V_dp)")
      ->capture_default_str();
  cmd.add_option("--variant", a.variant,
                 "gtrs-dense, gtrs-e: hydra-mdp, gtrs-dense or gtrs-aug weights (gtrs-aug's "
                 "default: gtrs-aug)")
      ->capture_default_str();
  cmd.add_flag("--refined", a.refined,
               "gtrs-dense, gtrs-aug: pick among the first stage's top-k by the scorer's "
               "refinement stage (GTRS-Aug; default: the first-stage scores)");
  cmd.add_option("--endpoint", a.endpoint,
                 "external: HOST:PORT of a planner server (gtrs_planner.proto; "
                 "python/gtrs_bench/planner_server.py)");
  cmd.add_option("--planner-cmd", a.planner_cmd,
                 "external: a command that starts a planner server at $GTRS_PLANNER_ADDRESS; the "
                 "harness starts it, waits for its handshake and stops it");
  cmd.add_option(
         "--candidate-block", a.candidate_block,
         "gtrs-dense: candidates attend within strided blocks of this size (-1: as many as the "
         "checkpoint was trained on, 0: the whole set)")
      ->capture_default_str();
}

void AddRunCommand(CLI::App& app, const sim::WorldFactory& factory, const SuiteRunner& over_mpi) {
  auto run = std::make_shared<RunArgs>();
  CLI::App* run_cmd = app.add_subcommand("run", Describe("run"));
  run_cmd->add_option("--suite", run->suite_path, "Suite file (gtrs-suite/1 JSON)")->required();
  std::string known;
  for (const std::string& n : PlannerNames()) known += (known.empty() ? "" : ", ") + n;
  run_cmd
      ->add_option("--planner", run->planner,
                   "A registered planner (" + known +
                       "; planner/README.md), or several, comma-separated: each is evaluated on "
                       "the same warmed-up simulator into --out/<planner>")
      ->check(CLI::Validator(
          [known](std::string& list) {
            const std::vector<std::string> names = PlannerNames();
            for (const std::string& n : SplitList(list))
              if (std::find(names.begin(), names.end(), n) == names.end())
                return "unknown planner '" + n + "' (known: " + known + ")";
            return std::string();
          },
          "PLANNER[,PLANNER...]"))
      ->capture_default_str();
  run_cmd
      ->add_option("--mode", run->mode,
                   "Evaluation mode (open-loop: the stage-1 scenes of the expert's drive, "
                   "scored without rollouts or stage 2)")
      ->check(CLI::IsMember({"two-stage", "closed-loop", "open-loop"}))
      ->capture_default_str();
  run_cmd->add_option("--traffic", run->traffic, "Traffic in stage-2 rollouts (two-stage)")
      ->check(CLI::IsMember({"reactive", "log-replay"}))
      ->capture_default_str();
  run_cmd->add_option("--jobs", run->jobs, "Worker processes")->capture_default_str();
  run_cmd->add_option("--out", run->out_dir,
                      "Results folder (default: results/<suite>_<planner>_<mode>)");
  run_cmd->add_option("--limit", run->limit, "Only the first N scenarios");
  run_cmd->add_option("--shard", run->shard,
                      "I/N: only shard I of N (0 <= I < N; a scenario's shard is a hash of its "
                      "name); `gtrs-bench merge` joins the N folders into the whole run");
  run_cmd->add_flag("!--no-human-filter", run->human_filter, "Do not apply NAVSIM's human filter");
  AddPlannerLimitOptions(*run_cmd, *run);
  run_cmd
      ->add_option("--metric", run->metric,
                   "Metric version: navsim-v2-epdms, navsim-v2-epdms-pre151 or "
                   "navsim-v2-epdms-one-stage (docs/epdms.md)")
      ->capture_default_str();
  run_cmd->add_flag("!--no-progress", run->progress, "No progress bar");
  run->db = results::kDefaultStore;
  run_cmd->add_option("--db", run->db, "Results store to record the run in")->capture_default_str();
  run_cmd->add_flag_callback(
      "--no-db", [run] { run->db.clear(); }, "Do not record the run");
  run_cmd->add_option("--diagnostics", run->diagnostics_dir,
                      "Closed loop: per-plan pose, SUMO lane, route and failure details in "
                      "DIR/<scenario>/plans.csv, "
                      "failing plans as scene files");
  AddViewOptions(*run_cmd, run->views);
  run_cmd
      ->add_option("--checkpoint", run->planner_args.checkpoint,
                   "gtrs-dense, gtrs-aug: a `gtrs-bench train` folder, or several, "
                   "comma-separated (one results folder each, --out/<planner>-<folder name>); "
                   "gtrs-aug's default is data/models/gtrs_aug")
      ->capture_default_str();
  AddLearnedPlannerOptions(*run_cmd, run->planner_args);
  if (over_mpi)
    run_cmd->add_flag("--mpi", run->mpi,
                      "Under mpirun: spread the scenarios over the ranks (each with its own "
                      "--jobs workers); rank 0 writes --out as one process would");
  run_cmd->callback([run, factory, over_mpi] {
    const scenarios::Suite suite = scenarios::LoadSuite(run->suite_path);
    if (run->mpi)
      over_mpi(*run, suite, factory, std::cout, std::cerr);
    else
      RunSuite(*run, suite, factory, std::cout, std::cerr);
  });
}

}  // namespace gtrs::bench
