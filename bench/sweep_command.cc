#include "bench/sweep_command.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "bench/command_list.h"
#include "bench/corruptions.h"
#include "bench/planners.h"
#include "bench/results/compare.h"
#include "bench/results/report_html.h"
#include "bench/results/store.h"
#include "bench/workers.h"
#include "core/error.h"
#include "core/json_reader.h"
#include "scenarios/suite_io.h"

namespace gtrs::bench {

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  return out;
}

double Number(const std::string& s, const std::string& flag) {
  size_t used = 0;
  double v = NAN;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
  }
  core::Require(used == s.size() && std::isfinite(v), flag, "not a number: '" + s + "'");
  return v;
}

std::string Short(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// "A,B,C" or "FROM:TO:STEP" (inclusive).
std::vector<double> NumberList(const std::string& text, const std::string& flag) {
  std::vector<double> out;
  const std::vector<std::string> range = Split(text, ':');
  if (range.size() == 3) {
    const double from = Number(range[0], flag), to = Number(range[1], flag),
                 step = Number(range[2], flag);
    core::Require(step != 0.0 && (to - from) / step >= 0.0 && (to - from) / step <= 1000.0, flag,
                  "FROM:TO:STEP must reach TO from FROM in at most 1000 steps, got '" + text + "'");
    const int n = static_cast<int>(std::floor((to - from) / step + 1e-9));
    for (int k = 0; k <= n; ++k) out.push_back(from + k * step);
    return out;
  }
  core::Require(range.size() == 1, flag, "expected A,B,C or FROM:TO:STEP, got '" + text + "'");
  for (const std::string& item : Split(text, ',')) out.push_back(Number(item, flag));
  core::Require(!out.empty(), flag, "no values");
  return out;
}

// The stage-1 plan changes against the clean setting (null when a folder
// has no plans.csv), in sweep.json's field names.
ordered_json Decisions(const std::optional<results::PlanChanges>& p) {
  if (!p) return nullptr;
  return {{"scenes", p->scenes},
          {"flip_rate", p->rate()},
          {"mean_displacement_m", p->mean_displacement_m},
          {"mean_endpoint_displacement_m", p->mean_endpoint_displacement_m}};
}

// The clean score and [family][severity] scores of one planner, from the
// settings' order.
CorruptionScores ScoresBySetting(const CorruptionSet& set,
                                 const std::vector<SweepSetting>& settings,
                                 const std::vector<double>& scores) {
  std::map<std::string, double> by_label;
  for (size_t k = 0; k < settings.size(); ++k) by_label[settings[k].label] = scores[k];
  CorruptionScores out;
  out.clean = by_label.at("clean");
  for (const CorruptionFamily& f : set.families) {
    std::vector<double> v;
    for (size_t k = 0; k < f.severities.size(); ++k)
      v.push_back(by_label.at(f.name + "_" + std::to_string(k + 1)));
    out.families.push_back(v);
  }
  return out;
}

// A reference planner's scores from its corruption sweep: the same set (name,
// version and bytes) on the same suite, one planner.
CorruptionScores ReferenceScores(const std::string& dir, const CorruptionSet& set,
                                 const scenarios::Suite& suite) {
  const std::string file = (fs::path(dir) / "sweep.json").string();
  const nlohmann::json j = core::ReadJsonFile(file, "sweep result (sweep.json)");
  core::Require(j.contains("corruptions"), "--reference",
                file + " is not a corruption sweep (no \"corruptions\")");
  const nlohmann::json& c = j["corruptions"];
  core::Require(c.value("name", "") == set.name && c.value("version", 0) == set.version &&
                    c.value("hash", "") == set.hash,
                "--reference",
                file + " ran corruption set " + c.value("name", "?") + " v" +
                    std::to_string(c.value("version", 0)) + " (" + c.value("hash", "?") +
                    "), this sweep runs " + set.name + " v" + std::to_string(set.version) + " (" +
                    set.hash + ")");
  core::Require(j["suite"].value("hash", "") == suite.hash, "--reference",
                file + " ran suite " + j["suite"].value("name", "?") + " (" +
                    j["suite"].value("hash", "?") + "), this sweep " + suite.name + " (" +
                    suite.hash + ")");
  const nlohmann::json& planners = c["planners"];
  core::Require(planners.size() == 1, "--reference",
                file + " holds " + std::to_string(planners.size()) +
                    " planners; a reference is one planner's sweep");
  CorruptionScores out;
  out.clean = planners[0]["clean"].get<double>();
  out.families = planners[0]["scores"].get<std::vector<std::vector<double>>>();
  return out;
}

ordered_json Optional(const std::optional<double>& v) {
  return v ? ordered_json(*v) : ordered_json(nullptr);
}

ordered_json SummaryJson(const CorruptionSummary& s) {
  ordered_json families = ordered_json::array();
  for (const FamilySummary& f : s.families)
    families.push_back({{"family", f.family},
                        {"mean", f.mean},
                        {"worst", f.worst},
                        {"drop", f.drop},
                        {"relative_drop", f.relative_drop},
                        {"ce", Optional(f.ce)},
                        {"relative_ce", Optional(f.relative_ce)}});
  return {{"clean", s.clean},
          {"mean", s.mean},
          {"worst", s.worst},
          {"mce", Optional(s.mce)},
          {"relative_mce", Optional(s.relative_mce)},
          {"families", families}};
}

std::string Cell(const std::optional<double>& v) {
  if (!v) return "";
  std::ostringstream os;
  os.precision(17);
  os << *v;
  return os.str();
}

std::string SummaryCsv(const std::string& planner, const CorruptionSummary& s) {
  std::ostringstream os;
  os.precision(17);
  for (const FamilySummary& f : s.families)
    os << planner << ',' << f.family << ',' << f.mean << ',' << f.worst << ',' << f.drop << ','
       << f.relative_drop << ',' << Cell(f.ce) << ',' << Cell(f.relative_ce) << '\n';
  os << planner << ",all," << s.mean << ',' << s.worst << ',' << s.clean - s.mean << ','
     << (s.clean > 0 ? (s.clean - s.mean) / s.clean : 0.0) << ',' << Cell(s.mce) << ','
     << Cell(s.relative_mce) << '\n';
  return os.str();
}

std::string SummaryTable(const std::string& planner, const CorruptionSummary& s) {
  std::ostringstream os;
  const auto num = [](const std::optional<double>& v) {
    char buf[32];
    if (!v) return std::string("-");
    std::snprintf(buf, sizeof buf, "%.3f", *v);
    return std::string(buf);
  };
  char head[160];
  std::snprintf(head, sizeof head, "\ncorruptions, %s (clean %.4f)\n%-16s%8s%8s%8s%10s%8s%8s\n",
                planner.c_str(), s.clean, "family", "mean", "worst", "delta", "rel.drop", "CE",
                "rel.CE");
  os << head;
  const auto line = [&](const std::string& name, double mean, double worst, double drop, double rel,
                        const std::optional<double>& ce, const std::optional<double>& rce) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%-16s%8.4f%8.4f%+8.4f%9.1f%%%8s%8s\n", name.c_str(), mean,
                  worst, -drop, 100.0 * rel, num(ce).c_str(), num(rce).c_str());
    os << buf;
  };
  for (const FamilySummary& f : s.families)
    line(f.family, f.mean, f.worst, f.drop, f.relative_drop, f.ce, f.relative_ce);
  const double drop = s.clean - s.mean;
  line("all", s.mean, s.worst, drop, s.clean > 0 ? drop / s.clean : 0.0, s.mce, s.relative_mce);
  return os.str();
}

}  // namespace

namespace {

// One value of one axis: its label part, the value as given, and what it
// changes in the views.
struct AxisValue {
  std::string label, value;
  bool clean = false;
  std::function<void(ViewArgs&)> apply;
};

struct Axis {
  std::string name;  // "rotation", ...
  std::vector<AxisValue> values;
};

std::vector<Axis> Axes(const SweepArgs& args) {
  std::vector<Axis> axes;
  const auto numeric = [&](const std::string& text, const char* flag, const char* name,
                           double ViewArgs::*field) {
    std::vector<double> values = NumberList(text, flag);
    if (std::find(values.begin(), values.end(), 0.0) == values.end()) values.push_back(0.0);
    std::sort(values.begin(), values.end());  // the curve's x order
    Axis axis{name, {}};
    for (double v : values)
      axis.values.push_back({std::string(name) + "_" + Short(v), Short(v), v == 0.0,
                             [field, v](ViewArgs& views) { views.*field = v; }});
    axes.push_back(axis);
  };
  if (!args.rotation.empty())
    numeric(args.rotation, "--rotation", "rotation", &ViewArgs::rotation_deg);
  if (!args.pitch.empty()) numeric(args.pitch, "--pitch", "pitch", &ViewArgs::pitch_deg);
  if (!args.roll.empty()) numeric(args.roll, "--roll", "roll", &ViewArgs::roll_deg);
  if (!args.shift.empty()) {
    Axis axis{"shift", {}};
    bool has_clean = false;
    for (const std::string& item : Split(args.shift, ';')) {
      const std::vector<std::string> d = Split(item, ',');
      core::Require(d.size() == 3, "--shift", "expected DX,DY,DZ;DX,DY,DZ..., got '" + item + "'");
      std::string label = "shift";
      bool zero = true;
      for (const std::string& x : d) {
        const double v = Number(x, "--shift");
        label += "_" + Short(v);
        zero = zero && v == 0.0;
      }
      const std::string shift = zero ? "" : item;
      axis.values.push_back({label, item, zero, [shift](ViewArgs& v) { v.shift = shift; }});
      has_clean = has_clean || zero;
    }
    if (!has_clean)
      axis.values.insert(axis.values.begin(),
                         {"shift_0_0_0", "0,0,0", true, [](ViewArgs& v) { v.shift.clear(); }});
    axes.push_back(axis);
  }
  if (!args.degrade.empty()) {
    Axis axis{"degrade", {{"degrade_suite", "the suite's", true, [](ViewArgs&) {}}}};
    const std::vector<std::string> specs = Split(args.degrade, ';');
    for (size_t i = 0; i < specs.size(); ++i) {
      const std::string spec = specs[i];
      axis.values.push_back({"degrade_" + std::to_string(i + 1), spec, false,
                             [spec](ViewArgs& v) { v.degrade = spec; }});
    }
    axes.push_back(axis);
  }
  if (!args.view_size.empty()) {
    Axis axis{"view", {}};
    const std::vector<std::string> sizes = Split(args.view_size, ';');
    for (size_t i = 0; i < sizes.size(); ++i) {
      const std::string size = sizes[i];
      axis.values.push_back(
          {"view_" + size, size, i == 0, [size](ViewArgs& v) { v.view_size = size; }});
    }
    axes.push_back(axis);
  }
  if (!args.degrade_suite.empty()) {
    const CorruptionSet set =
        LoadCorruptions(ResolveCorruptionFile(args.degrade_suite, args.run.suite_path));
    Axis axis{"corruption", {{"clean", "clean", true, [](ViewArgs&) {}}}};
    for (const CorruptionFamily& f : set.families)
      for (size_t k = 0; k < f.severities.size(); ++k) {
        const std::string spec = f.severities[k];
        axis.values.push_back({f.name + "_" + std::to_string(k + 1),
                               f.name + " " + std::to_string(k + 1), false,
                               [spec](ViewArgs& v) { v.corruption = spec; }});
      }
    axes.push_back(axis);
  }
  return axes;
}

}  // namespace

std::vector<SweepSetting> SweepSettings(const SweepArgs& args) {
  const std::vector<Axis> axes = Axes(args);
  core::Require(!axes.empty() && axes.size() <= 2, "sweep",
                "give one axis (or two for a grid): --rotation, --pitch, --roll, --shift, "
                "--degrade, --view-size or --degrade-suite (got " +
                    std::to_string(axes.size()) + ")");
  core::Require(axes.size() == 1 || axes[0].name != "corruption" && axes[1].name != "corruption",
                "--degrade-suite", "is an axis of its own: it cannot form a grid");
  core::Require(args.reference.empty() || args.degrade_suite.size(), "--reference",
                "compares corruption sweeps: give --degrade-suite too");
  std::vector<SweepSetting> out;
  if (axes.size() == 1) {
    for (const AxisValue& v : axes[0].values) {
      SweepSetting s{v.label, v.value, args.run.views, v.clean};
      v.apply(s.views);
      s.x = v.value;
      out.push_back(s);
    }
  } else {
    // Grid: the first axis is each curve's x, one curve per value of the second.
    for (const AxisValue& b : axes[1].values)
      for (const AxisValue& a : axes[0].values) {
        SweepSetting s{a.label + "_" + b.label, a.value + " " + b.value, args.run.views,
                       a.clean && b.clean};
        a.apply(s.views);
        b.apply(s.views);
        s.x = a.value;
        s.series = axes[1].name + " " + b.value;
        out.push_back(s);
      }
  }
  for (size_t i = 0; i < out.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      core::Require(out[i].label != out[j].label, "sweep",
                    "setting " + out[i].label + " is given twice");
  return out;
}

std::vector<std::string> SweepAxisNames(const SweepArgs& args) {
  std::vector<std::string> names;
  for (const Axis& a : Axes(args)) names.push_back(a.name);
  return names;
}

std::string RunSweep(const SweepArgs& args, const scenarios::Suite& suite,
                     const sim::WorldFactory& factory, std::ostream& out, std::ostream& progress) {
  const std::vector<SweepSetting> settings = SweepSettings(args);
  // Every axis changes the views only: a planner that takes none would give
  // a flat curve for the wrong reason.
  if (!args.allow_blind) {
    std::istringstream names(args.run.planner);
    for (std::string name; std::getline(names, name, ',');)
      core::Require(BuildPlanner(name, args.run.planner_args).planner->needs_cameras(), "--planner",
                    "'" + name +
                        "' takes no camera views, so a sweep of them changes nothing "
                        "(--allow-blind runs it anyway, e.g. as a flat control)");
  }
  RunArgs run = args.run;
  const bool corruption = !args.degrade_suite.empty();
  const std::vector<std::string> axes = SweepAxisNames(args);
  std::string axis = axes.front();
  if (axes.size() == 2) axis += "+" + axes.back();
  std::optional<CorruptionSet> set;
  std::optional<CorruptionScores> reference;
  if (corruption) {
    set = LoadCorruptions(ResolveCorruptionFile(args.degrade_suite, args.run.suite_path));
    if (!args.reference.empty()) reference = ReferenceScores(args.reference, *set, suite);
  }
  if (run.out_dir.empty())
    run.out_dir = (fs::path("results") / (suite.name + "_sweep_" + axes.front() +
                                          (axes.size() == 2 ? "_" + axes.back() : std::string())))
                      .string();
  for (const SweepSetting& s : settings) run.view_settings.push_back({s.label, s.views});
  std::vector<std::string> folders;
  std::ostringstream tables;
  if (!args.merge.empty()) {
    core::Require(run.shard.empty(), "--merge", "joins shards; leave out --shard");
    // Each setting's folder from the same folder of every shard.
    for (const std::string& folder : EntryFolders(run, suite)) {
      const fs::path part = fs::relative(folder, run.out_dir);
      std::vector<std::string> dirs;
      for (const std::string& d : args.merge) dirs.push_back((fs::path(d) / part).string());
      MergeShards(dirs, folder, run.db, tables);
      folders.push_back(folder);
    }
  } else {
    RunSuite(run, suite, factory, tables, progress, &folders);
  }
  if (!run.shard.empty()) {
    out << "sweep shard " << run.shard << " of " << settings.size() << " settings in "
        << run.out_dir << ": join the shards with the same sweep flags and --merge DIR,DIR...\n";
    return run.out_dir;
  }
  const size_t per_setting = folders.size() / settings.size();  // planners x checkpoints
  size_t clean = 0;
  while (!settings[clean].clean) ++clean;

  results::CompareOptions compare;
  compare.resample = args.resample;
  compare.allow_option_diff = true;  // the views differ, by design
  ordered_json rows = ordered_json::array();
  // Per column (the score and the multiplicative sub-metrics), one curve
  // per planner; the band is the delta's interval around the clean value.
  std::vector<std::string> x_labels;
  for (const SweepSetting& st : settings)
    if (std::find(x_labels.begin(), x_labels.end(), st.x) == x_labels.end())
      x_labels.push_back(st.x);
  std::map<std::string, std::vector<results::ChartSeries>> charts;
  metrics::MetricVersion compared_version = metrics::MetricVersion::kEpdms;
  std::string csv;
  std::ostringstream table;
  table << std::left << std::setw(22) << "setting" << std::setw(20) << "planner" << std::right
        << std::setw(8) << "score" << std::setw(10) << "delta"
        << "  95 % CI                flips     shift\n";
  ordered_json corruption_rows = ordered_json::array();
  std::string corruption_csv = "planner,family,mean,worst,drop,relative_drop,ce,relative_ce\n";
  std::ostringstream corruption_table;
  std::vector<results::ChartSeries> corruption_curves;
  for (size_t g = 0; g < per_setting; ++g) {
    std::vector<double> setting_scores;
    std::string planner_name;
    const std::string base_dir = folders[clean * per_setting + g];
    const results::NamedRun base{base_dir, results::ReadRunFolder(base_dir)};
    std::map<std::pair<std::string, std::string>, results::ChartSeries> curves;  // metric, series
    for (size_t k = 0; k < settings.size(); ++k) {
      const std::string dir = folders[k * per_setting + g];
      const results::NamedRun next{dir, results::ReadRunFolder(dir)};
      const results::Comparison c = results::CompareRuns(base, next, compare);
      compared_version = c.version;
      const metrics::MetricVersionInfo& info = metrics::VersionInfo(c.version);
      const std::string planner = next.run.manifest["planner"].value("name", "");
      const ordered_json decisions = Decisions(c.plans);
      ordered_json row = {{"setting", settings[k].label},
                          {"value", settings[k].value},
                          {"clean", settings[k].clean},
                          {"planner", planner},
                          {"folder", dir},
                          {"score", c.score.next},
                          {"delta", c.score.delta},
                          {"ci_low", c.score.ci_low},
                          {"ci_high", c.score.ci_high},
                          {"p_value", c.score.p_value}};
      ordered_json values, deltas;
      for (const results::MetricDelta& m : c.metrics) {
        const bool final_section =
            m.section == (c.mode == "closed-loop" || !info.two_stage ? results::Section::kStageOne
                                                                     : results::Section::kCombined);
        if (!final_section) continue;
        values[m.key] = m.delta.next;
        deltas[m.key] = m.delta.delta;
        results::ChartSeries& curve = curves[{m.key, settings[k].series}];
        curve.name = planner + (settings[k].series.empty() ? "" : ", " + settings[k].series);
        curve.y.push_back(m.delta.next);
        curve.low.push_back(m.delta.base + m.delta.ci_low);
        curve.high.push_back(m.delta.base + m.delta.ci_high);
      }
      if (!settings[k].series.empty()) {
        row["x"] = settings[k].x;
        row["series"] = settings[k].series;
      }
      row["decisions"] = decisions;
      row["metrics"] = values;
      row["deltas"] = deltas;
      if (csv.empty()) {
        csv =
            "setting,value,planner,score,delta,ci_low,ci_high,p_value,flip_rate,"
            "mean_displacement_m";
        for (const auto& [key, v] : values.items()) csv += "," + key;
        for (const auto& [key, v] : deltas.items()) csv += ",delta_" + key;
        csv += "\n";
      }
      std::ostringstream line;
      line.precision(17);
      line << settings[k].label << ",\"" << settings[k].value << "\"," << planner << ','
           << c.score.next << ',' << c.score.delta << ',' << c.score.ci_low << ','
           << c.score.ci_high << ',' << c.score.p_value << ','
           << (decisions.is_null() ? "" : decisions["flip_rate"].dump()) << ','
           << (decisions.is_null() ? "" : decisions["mean_displacement_m"].dump());
      for (const auto& [key, v] : values.items()) line << ',' << v.get<double>();
      for (const auto& [key, v] : deltas.items()) line << ',' << v.get<double>();
      csv += line.str() + "\n";
      char ci[64];
      std::snprintf(ci, sizeof ci, "[%+.4f, %+.4f]", c.score.ci_low, c.score.ci_high);
      table << std::left << std::setw(22) << settings[k].label << std::setw(20) << planner
            << std::right << std::fixed << std::setprecision(4) << std::setw(8) << c.score.next
            << std::showpos << std::setw(10) << c.score.delta << std::noshowpos << "  " << ci;
      if (!decisions.is_null())
        table << std::setw(8) << std::setprecision(3) << decisions["flip_rate"].get<double>()
              << std::setw(9) << std::setprecision(2)
              << decisions["mean_displacement_m"].get<double>() << " m";
      table << "\n";
      rows.push_back(row);
      setting_scores.push_back(c.score.next);
      planner_name = planner;
    }
    for (auto& [key, curve] : curves) charts[key.first].push_back(std::move(curve));
    if (set) {
      const CorruptionScores scores = ScoresBySetting(*set, settings, setting_scores);
      const CorruptionSummary summary =
          SummarizeCorruptions(*set, scores, reference ? &*reference : nullptr);
      corruption_rows.push_back({{"planner", planner_name},
                                 {"clean", scores.clean},
                                 {"scores", scores.families},
                                 {"summary", SummaryJson(summary)}});
      corruption_csv += SummaryCsv(planner_name, summary);
      corruption_table << SummaryTable(planner_name, summary);
      for (size_t f = 0; f < set->families.size(); ++f) {
        results::ChartSeries curve;
        curve.name = (per_setting > 1 ? planner_name + " " : "") + set->families[f].name;
        curve.y.push_back(scores.clean);
        for (double v : scores.families[f]) curve.y.push_back(v);
        corruption_curves.push_back(curve);
      }
    }
  }
  const metrics::MetricVersionInfo& version = metrics::VersionInfo(compared_version);
  std::vector<std::pair<std::string, std::string>> pictures;  // for the page
  for (int k = 0; k < version.num_columns && !corruption; ++k) {
    const metrics::VersionColumn& col = version.columns[static_cast<size_t>(k)];
    if (col.role == metrics::MetricRole::kWeighted || !charts.count(col.key)) continue;
    const std::string title = std::string(col.header) + " against " + axes.front() +
                              (axes.size() == 2 ? ", one curve per " + axes.back() : "");
    pictures.push_back(
        {title, results::LineChartSvg(title + " (band: 95 % scenario-bootstrap interval)", x_labels,
                                      charts[col.key])});
    WriteFile(fs::path(run.out_dir) / ("sweep_" + std::string(col.key) + ".svg"),
              pictures.back().second);
  }
  ordered_json sweep = {{"axis", axis},
                        {"axes", axes},
                        {"suite", {{"name", suite.name}, {"hash", suite.hash}}},
                        {"mode", run.mode},
                        {"resamples", args.resample.resamples},
                        {"seed", args.resample.seed},
                        {"clean", settings[clean].label},
                        {"results", rows}};
  if (set) {
    std::vector<std::string> severities = {"clean"};
    for (size_t k = 0; k < set->families.front().severities.size(); ++k)
      severities.push_back(std::to_string(k + 1));
    const std::string title = "Score against corruption severity, one line per family";
    pictures.push_back({title, results::LineChartSvg(title, severities, corruption_curves)});
    WriteFile(fs::path(run.out_dir) / "corruption_score.svg", pictures.back().second);
    WriteFile(fs::path(run.out_dir) / "corruption.csv", corruption_csv);
    sweep["corruptions"] = {{"name", set->name},
                            {"version", set->version},
                            {"hash", set->hash},
                            {"file", set->file},
                            {"reference", args.reference.empty() ? ordered_json(nullptr)
                                                                 : ordered_json(args.reference)},
                            {"planners", corruption_rows}};
  }
  WriteFile(fs::path(run.out_dir) / "sweep.json", sweep.dump(1) + "\n");
  WriteFile(fs::path(run.out_dir) / "report.html", results::SweepHtml(sweep, pictures));
  WriteFile(fs::path(run.out_dir) / "sweep.csv", csv);
  out << table.str() << corruption_table.str() << "sweep of " << settings.size() << " settings in "
      << run.out_dir
      << (set ? " (report.html, sweep.json, sweep.csv, corruption.csv, corruption_score.svg; "
              : " (report.html, sweep.json, sweep.csv, sweep_<metric>.svg; ")
      << "each setting's results folder beside them)\n";
  return run.out_dir;
}

void AddSweepCommand(CLI::App& app, const sim::WorldFactory& factory) {
  auto sw = std::make_shared<SweepArgs>();
  sw->run.db = results::kDefaultStore;
  CLI::App* cmd = app.add_subcommand("sweep", Describe("sweep"));
  cmd->add_option("--suite", sw->run.suite_path, "Suite file (gtrs-suite/1 JSON)")->required();
  cmd->add_option("--planner", sw->run.planner, "Planner(s), comma-separated")
      ->capture_default_str();
  cmd->add_option("--checkpoint", sw->run.planner_args.checkpoint,
                  "gtrs-dense, gtrs-aug: checkpoint(s)")
      ->capture_default_str();
  AddLearnedPlannerOptions(*cmd, sw->run.planner_args);
  cmd->add_option("--mode", sw->run.mode,
                  "two-stage, closed-loop or open-loop (the stage-1 scenes of the expert's drive, "
                  "no rollouts: fast)")
      ->check(CLI::IsMember({"two-stage", "closed-loop", "open-loop"}))
      ->capture_default_str();
  cmd->add_option("--rotation", sw->rotation, "Rig yaw, degrees: A,B,C or FROM:TO:STEP");
  cmd->add_option("--pitch", sw->pitch, "Rig pitch, degrees: A,B,C or FROM:TO:STEP");
  cmd->add_option("--roll", sw->roll, "Rig roll, degrees: A,B,C or FROM:TO:STEP");
  cmd->add_option("--shift", sw->shift, "Rig shifts, metres: DX,DY,DZ;DX,DY,DZ...");
  cmd->add_option("--degrade", sw->degrade,
                  "Degradation specs: SPEC;SPEC... (sim/render/degrade.h)");
  cmd->add_option("--view-size", sw->view_size,
                  "View sizes: WxH;WxH... (the first is the reference)");
  cmd->add_option("--degrade-suite", sw->degrade_suite,
                  "Corruption benchmark: a set's name (scenarios/corruptions/NAME.json) or file");
  cmd->add_option("--reference", sw->reference,
                  "With --degrade-suite: a reference planner's corruption sweep folder, for the "
                  "corruption error (CE) and relative CE");
  cmd->add_option("--jobs", sw->run.jobs, "Worker processes")->capture_default_str();
  AddPlannerLimitOptions(*cmd, sw->run);
  cmd->add_option("--limit", sw->run.limit, "Only the first N scenarios");
  cmd->add_option("--out", sw->run.out_dir, "Sweep folder (default: results/<suite>_sweep_<axis>)");
  cmd->add_option("--resamples", sw->resample.resamples, "Bootstrap draws of each delta's interval")
      ->capture_default_str();
  cmd->add_option("--seed", sw->resample.seed, "Seed of the draws")->capture_default_str();
  cmd->add_option("--db", sw->run.db, "Results store")->capture_default_str();
  cmd->add_flag_callback(
      "--no-db", [sw] { sw->run.db.clear(); }, "Do not record the runs");
  cmd->add_flag("!--no-progress", sw->run.progress, "No progress bar");
  cmd->add_flag("--allow-blind", sw->allow_blind,
                "Sweep a planner that takes no cameras too (a flat control)");
  cmd->add_option("--shard", sw->run.shard,
                  "I/N: only shard I of N of the scenarios (0-based; by a hash of the scenario "
                  "name), every setting; no curves");
  cmd->add_option("--merge", sw->merge,
                  "Sweep shard folders (the same flags with --shard I/N), comma-separated: join "
                  "them into --out and draw the curves instead of running")
      ->delimiter(',');
  cmd->callback([sw, factory] {
    RunSweep(*sw, scenarios::LoadSuite(sw->run.suite_path), factory, std::cout, std::cerr);
  });
}

}  // namespace gtrs::bench
