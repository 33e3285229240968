#include "bench/results/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/json_reader.h"

namespace gtrs::bench::results {

namespace {

using nlohmann::ordered_json;

// Settings that do not change what is scored: how many workers ran, and
// whether views were rendered (a property of the planner, not an option).
bool Ignored(const std::string& path) { return path == "options.jobs" || path == "views.rendered"; }

std::string Join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string s;
  for (const std::string& p : parts) s += (s.empty() ? "" : sep) + p;
  return s;
}

std::string VersionList(const std::vector<metrics::MetricVersion>& versions) {
  std::vector<std::string> names;
  for (metrics::MetricVersion v : versions) names.push_back(metrics::VersionInfo(v).name);
  return Join(names, ", ");
}

bool Has(const std::vector<metrics::MetricVersion>& versions, metrics::MetricVersion v) {
  return std::find(versions.begin(), versions.end(), v) != versions.end();
}

std::string HarnessFailure(const RunFolder& run, const std::string& scenario) {
  if (run.summary.contains("harness_failures"))
    for (const auto& f : run.summary["harness_failures"])
      if (f.value("scenario", "") == scenario) return f.value("error", "harness failure");
  return "";
}

PairedSums Sums(const RunScores& b, const RunScores& n,
                const std::vector<std::pair<int, int>>& pairs, Section section, int column) {
  PairedSums s;
  const int sec = static_cast<int>(section);
  for (const auto& [i, j] : pairs) {
    const ScenarioScores& x = b.scenarios[static_cast<size_t>(i)];
    const ScenarioScores& y = n.scenarios[static_cast<size_t>(j)];
    s.base_sum.push_back(x.sum[sec][column]);
    s.base_count.push_back(x.count[sec]);
    s.new_sum.push_back(y.sum[sec][column]);
    s.new_count.push_back(y.count[sec]);
  }
  return s;
}

bool Passes(double v) { return v >= 1.0; }

std::string Fixed(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Signed(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%+.*f", digits, v == 0.0 ? 0.0 : v);
  return buf;
}

std::string Ci(const PairedDelta& d) {
  return "[" + Signed(d.ci_low) + ", " + Signed(d.ci_high) + "]";
}

// "12 of 48 stage-1 plans changed (25.0 %), mean pose shift 0.40 m".
std::string PlanChangesLine(const PlanChanges& p) {
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "%d of %d stage-1 plans changed (%.1f %%), mean pose shift %.2f m, endpoint %.2f m",
                p.changed, p.scenes, 100.0 * p.rate(), p.mean_displacement_m,
                p.mean_endpoint_displacement_m);
  return buf;
}

std::string PValue(const PairedDelta& d) {
  if (d.p_value < 1e-4) return "< 0.0001";
  return Fixed(d.p_value) + (d.exact_p ? " (exact)" : "");
}

std::string Percent(double level) {
  std::ostringstream os;
  os << level * 100.0;
  return os.str() + " %";
}

const char* ScoreName(const Comparison& c) {
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(c.version);
  return info.columns[static_cast<size_t>(info.num_columns - 1)].header;
}

std::vector<Section> Sections(const Comparison& c) {
  bool two = false;
  for (const MetricDelta& m : c.metrics) two = two || m.section != Section::kStageOne;
  if (two) return {Section::kStageOne, Section::kStageTwo, Section::kCombined};
  return {Section::kStageOne};
}

std::string VerdictLine(const Comparison& c) {
  const std::string level = Percent(c.resample.level);
  if (c.verdict == "better")
    return "NEW is better than BASE: the " + level + " CI of the delta lies above 0";
  if (c.verdict == "worse")
    return "NEW is worse than BASE: the " + level + " CI of the delta lies below 0";
  return "no difference detected at " + level + ": the CI of the delta contains 0";
}

ordered_json DeltaJson(const PairedDelta& d) {
  return {{"base", d.base},      {"new", d.next},        {"delta", d.delta},
          {"ci_low", d.ci_low},  {"ci_high", d.ci_high}, {"p_value", d.p_value},
          {"exact_p", d.exact_p}};
}

ordered_json ScoresJson(const metrics::MetricScores& s, metrics::MetricVersion v) {
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(v);
  ordered_json j;
  for (int k = 0; k < info.num_columns; ++k) {
    const metrics::VersionColumn& col = info.columns[static_cast<size_t>(k)];
    const std::optional<double> x = metrics::Get(s, col.slot);
    j[col.key] = x ? ordered_json(*x) : ordered_json(nullptr);
  }
  return j;
}

}  // namespace

std::vector<std::string> SettingDifferences(const NamedRun& base, const NamedRun& next) {
  std::vector<std::string> out;
  const ordered_json& a = base.run.manifest;
  const ordered_json& b = next.run.manifest;
  std::vector<core::JsonDifference<ordered_json>> d;
  for (const char* k : {"name", "hash"})
    core::JsonDifferences(a["suite"].value(k, ordered_json()), b["suite"].value(k, ordered_json()),
                          std::string("suite.") + k, false, Ignored, &d);
  for (const char* k : {"seeds", "options", "views"})
    core::JsonDifferences(a.value(k, ordered_json()), b.value(k, ordered_json()), k, false, Ignored,
                          &d);
  const auto show = [](const ordered_json& v) {
    return v.is_null() ? std::string("absent") : v.dump();
  };
  for (const auto& x : d)
    out.push_back(x.path + ": " + show(x.a) + " in BASE (" + base.name + "), " + show(x.b) +
                  " in NEW (" + next.name + ")");
  return out;
}

std::optional<PlanChanges> StageOnePlanChanges(const RunFolder& base, const RunFolder& next) {
  if (base.plans.empty() || next.plans.empty()) return std::nullopt;
  std::map<std::string, const core::Trajectory*> before;
  for (const sim::PlanRecord& p : base.plans) before[p.token] = &p.plan;
  std::set<std::string> stage_one;
  for (const sim::SceneRow& r : next.scenes)
    if (r.stage == 1) stage_one.insert(r.token);
  PlanChanges out;
  for (const sim::PlanRecord& p : next.plans) {
    const auto b = before.find(p.token);
    if (!stage_one.count(p.token) || b == before.end() || b->second->poses.empty() ||
        p.plan.poses.empty())
      continue;
    const std::vector<core::Pose2>& x = b->second->poses;
    const std::vector<core::Pose2>& y = p.plan.poses;
    const auto dist = [](const core::Pose2& u, const core::Pose2& v) {
      return std::hypot(u.x - v.x, u.y - v.y);
    };
    double sum = 0.0, most = 0.0;
    const size_t n = std::min(x.size(), y.size());
    for (size_t k = 0; k < n; ++k) {
      const double d = dist(x[k], y[k]);
      sum += d;
      most = std::max(most, d);
    }
    ++out.scenes;
    out.changed += most > 1e-6 || x.size() != y.size();
    out.mean_displacement_m += sum / static_cast<double>(n);
    out.mean_endpoint_displacement_m += dist(x.back(), y.back());
  }
  if (out.scenes == 0) return std::nullopt;
  out.mean_displacement_m /= out.scenes;
  out.mean_endpoint_displacement_m /= out.scenes;
  return out;
}

Comparison CompareRuns(const NamedRun& base, const NamedRun& next, const CompareOptions& options) {
  Comparison c;
  c.base_name = base.name;
  c.new_name = next.name;
  c.base_planner = base.run.manifest["planner"].value("name", "");
  c.new_planner = next.run.manifest["planner"].value("name", "");
  c.resample = options.resample;

  // One metric version on both sides.
  const std::vector<metrics::MetricVersion> bv = RowVersions(base.run), nv = RowVersions(next.run);
  core::Require(!bv.empty(), base.name, "holds no scored scenes");
  core::Require(!nv.empty(), next.name, "holds no scored scenes");
  c.version = options.metric.value_or(bv.front());
  const std::string vname = metrics::VersionInfo(c.version).name;
  if (!Has(bv, c.version) || !Has(nv, c.version))
    throw core::InputError(
        "compare", "BASE (" + base.name + ") was scored with " + VersionList(bv) + " and NEW (" +
                       next.name + ") with " + VersionList(nv) + ": " + vname +
                       " is not in both, and scores of two metric versions do not compare" +
                       (options.metric ? "" : " (pick one both have with --metric)"));

  const std::vector<std::string> diffs = SettingDifferences(base, next);
  if (!diffs.empty() && !options.allow_option_diff)
    throw core::InputError("compare",
                           "the runs were not evaluated alike (--allow-option-diff "
                           "compares them anyway):\n  " +
                               Join(diffs, "\n  "));
  c.option_differences = diffs;

  const RunScores b = ScoreRun(base.run, c.version, base.name);
  const RunScores n = ScoreRun(next.run, c.version, next.name);
  core::Require(b.mode == n.mode, "compare",
                "BASE is a " + b.mode + " run and NEW a " + n.mode + " run");
  c.mode = b.mode;

  // Scenarios both runs evaluated, in BASE's order.
  std::map<std::string, int> in_new;
  for (size_t j = 0; j < n.scenarios.size(); ++j)
    in_new[n.scenarios[j].scenario] = static_cast<int>(j);
  std::vector<std::pair<int, int>> pairs;
  std::set<std::string> in_base;
  for (size_t i = 0; i < b.scenarios.size(); ++i) {
    const std::string& s = b.scenarios[i].scenario;
    in_base.insert(s);
    const auto it = in_new.find(s);
    if (it != in_new.end()) {
      pairs.emplace_back(static_cast<int>(i), it->second);
      continue;
    }
    const std::string why = HarnessFailure(next.run, s);
    c.excluded.push_back(s + ": not evaluated in NEW" + (why.empty() ? "" : " (" + why + ")"));
  }
  for (const ScenarioScores& s : n.scenarios)
    if (!in_base.count(s.scenario)) {
      const std::string why = HarnessFailure(base.run, s.scenario);
      c.excluded.push_back(s.scenario + ": not evaluated in BASE" +
                           (why.empty() ? "" : " (" + why + ")"));
    }
  core::Require(!pairs.empty(), "compare", "the runs have no evaluated scenario in common");
  c.scenarios = static_cast<int>(pairs.size());

  // Every column of every section, on the same resamples.
  const PairedResampler resampler(c.scenarios, options.resample);
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(c.version);
  std::vector<Section> sections = {Section::kStageOne};
  if (b.two_stage) sections = {Section::kStageOne, Section::kStageTwo, Section::kCombined};
  for (Section sec : sections)
    for (int k = 0; k < info.num_columns; ++k) {
      const metrics::VersionColumn& col = info.columns[static_cast<size_t>(k)];
      MetricDelta m{sec, col.key, col.header,
                    resampler.Evaluate(Sums(b, n, pairs, sec, metrics::Index(col.slot)))};
      if (c.excluded.empty()) {
        // All scenarios paired: each side's value is its run's own aggregate, exactly.
        m.delta.base = b.aggregate[static_cast<size_t>(sec)][col.slot];
        m.delta.next = n.aggregate[static_cast<size_t>(sec)][col.slot];
        m.delta.delta = m.delta.next - m.delta.base;
      }
      c.metrics.push_back(m);
      if (sec == b.final_section && col.slot == metrics::Metric::kEpdms) c.score = m.delta;
    }
  c.verdict = c.score.ci_low > 0.0    ? "better"
              : c.score.ci_high < 0.0 ? "worse"
                                      : "no difference detected";

  // Per tag, each on its own resamples of the tagged scenarios (BASE's
  // tags; NEW's when BASE's manifest has none).
  std::map<std::string, std::vector<std::pair<int, int>>> tagged;
  for (const auto& p : pairs) {
    const ScenarioScores& x = b.scenarios[static_cast<size_t>(p.first)];
    const ScenarioScores& y = n.scenarios[static_cast<size_t>(p.second)];
    for (const std::string& t : x.tags.empty() ? y.tags : x.tags) tagged[t].push_back(p);
  }
  const int final_col = metrics::Index(metrics::Metric::kEpdms);
  for (const auto& [tag, tp] : tagged) {
    const PairedResampler r(static_cast<int>(tp.size()), options.resample);
    c.tags.push_back(
        {tag, static_cast<int>(tp.size()), r.Evaluate(Sums(b, n, tp, b.final_section, final_col))});
  }

  // Each scenario's own score.
  const int fs = static_cast<int>(b.final_section);
  for (const auto& [i, j] : pairs) {
    const ScenarioScores& x = b.scenarios[static_cast<size_t>(i)];
    const ScenarioScores& y = n.scenarios[static_cast<size_t>(j)];
    ScenarioDelta d{x.scenario, x.sum[fs][final_col] / x.count[fs],
                    y.sum[fs][final_col] / y.count[fs], 0.0};
    d.delta = d.next - d.base;
    c.per_scenario.push_back(d);
  }
  std::vector<ScenarioDelta> sorted = c.per_scenario;
  std::stable_sort(
      sorted.begin(), sorted.end(),
      [](const ScenarioDelta& x, const ScenarioDelta& y) { return x.delta < y.delta; });
  for (const ScenarioDelta& d : sorted)
    if (d.delta < 0.0 && static_cast<int>(c.regressions.size()) < options.top)
      c.regressions.push_back(d);
  for (auto it = sorted.rbegin(); it != sorted.rend(); ++it)
    if (it->delta > 0.0 && static_cast<int>(c.improvements.size()) < options.top)
      c.improvements.push_back(*it);

  // Flips of the multiplicative sub-metrics, scene by scene.
  std::set<std::string> paired_scenarios;
  for (const auto& p : pairs)
    paired_scenarios.insert(b.scenarios[static_cast<size_t>(p.first)].scenario);
  std::map<std::string, const sim::SceneRow*> new_rows;
  for (const sim::SceneRow& r : next.run.scenes)
    if (r.metric == c.version) new_rows[r.token] = &r;
  for (const sim::SceneRow& r : base.run.scenes) {
    if (r.metric != c.version || !paired_scenarios.count(r.scenario)) continue;
    const auto it = new_rows.find(r.token);
    if (it == new_rows.end()) continue;
    ++c.paired_scenes;
    const sim::SceneRow& s = *it->second;
    SceneFlip f{r.token, r.scenario, r.stage,  r.stage == 1 ? 1.0 : std::max(r.weight, s.weight),
                {},      false,      r.scores, s.scores};
    for (int k = 0; k < info.num_columns; ++k) {
      const metrics::VersionColumn& col = info.columns[static_cast<size_t>(k)];
      if (col.role != metrics::MetricRole::kMultiplicative) continue;
      const double x = metrics::Get(r.scores, col.slot).value_or(1.0);
      const double y = metrics::Get(s.scores, col.slot).value_or(1.0);
      if (Passes(x) == Passes(y)) continue;
      if (f.metrics.empty()) f.regression = Passes(x);
      f.metrics.push_back(col.key);
    }
    if (!f.metrics.empty()) c.flips.push_back(std::move(f));
  }
  std::stable_sort(c.flips.begin(), c.flips.end(), [](const SceneFlip& x, const SceneFlip& y) {
    if (x.weight != y.weight) return x.weight > y.weight;
    const double dx = std::abs(x.next.epdms - x.base.epdms),
                 dy = std::abs(y.next.epdms - y.base.epdms);
    if (dx != dy) return dx > dy;
    return x.token < y.token;
  });
  c.plans = StageOnePlanChanges(base.run, next.run);
  return c;
}

std::string ComparisonText(const Comparison& c) {
  std::ostringstream os;
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(c.version);
  for (const std::string& d : c.option_differences) os << "option differs: " << d << "\n";
  os << "BASE " << c.base_name << " (" << c.base_planner << ")  vs  NEW " << c.new_name << " ("
     << c.new_planner << ")\n";
  os << info.name << ", " << c.mode << ", " << c.scenarios << " scenarios and " << c.paired_scenes
     << " scenes paired, " << c.resample.resamples << " scenario resamples (seed "
     << c.resample.seed << ")\n";
  for (const std::string& e : c.excluded) os << "excluded: " << e << "\n";
  os << ScoreName(c) << "  BASE " << Fixed(c.score.base) << "  NEW " << Fixed(c.score.next)
     << "  delta " << Signed(c.score.delta) << "  " << Percent(c.resample.level) << " CI "
     << Ci(c.score) << "  p " << PValue(c.score) << "\n";
  os << "verdict: " << VerdictLine(c) << "\n\n";

  const std::vector<Section> sections = Sections(c);
  os << "sub-metric deltas (NEW - BASE, " << Percent(c.resample.level) << " CI)\n";
  char buf[256];
  std::snprintf(buf, sizeof buf, "  %-8s", "");
  os << buf;
  for (Section s : sections) {
    std::snprintf(buf, sizeof buf, "  %-27s", SectionTitle(s, c.mode));
    os << buf;
  }
  os << "\n";
  for (int k = 0; k < info.num_columns; ++k) {
    std::snprintf(buf, sizeof buf, "  %-8s", info.columns[static_cast<size_t>(k)].header);
    os << buf;
    for (Section s : sections)
      for (const MetricDelta& m : c.metrics)
        if (m.section == s && m.key == info.columns[static_cast<size_t>(k)].key) {
          std::snprintf(buf, sizeof buf, "  %s %-19s", Signed(m.delta.delta).c_str(),
                        Ci(m.delta).c_str());
          os << buf;
        }
    os << "\n";
  }
  if (!c.tags.empty()) {
    os << "\nper tag (" << ScoreName(c) << ")\n";
    for (const TagDelta& t : c.tags) {
      std::snprintf(buf, sizeof buf, "  %-18s %3d scenarios  %s -> %s  delta %s %s\n",
                    t.tag.c_str(), t.scenarios, Fixed(t.delta.base).c_str(),
                    Fixed(t.delta.next).c_str(), Signed(t.delta.delta).c_str(),
                    Ci(t.delta).c_str());
      os << buf;
    }
  }
  if (c.plans) os << "\n" << PlanChangesLine(*c.plans) << "\n";
  os << "\nflips of multiplicative sub-metrics: " << c.flips.size() << " scenes\n";
  const size_t shown = std::min<size_t>(c.flips.size(), 20);
  for (size_t i = 0; i < shown; ++i) {
    const SceneFlip& f = c.flips[i];
    os << "  " << (f.regression ? "fails " : "passes") << " " << Join(f.metrics, ",") << "  "
       << f.token << " (stage " << f.stage << ", weight " << Fixed(f.weight, 3) << ")  "
       << ScoreName(c) << " " << Fixed(f.base.epdms, 3) << " -> " << Fixed(f.next.epdms, 3) << "\n";
  }
  if (shown < c.flips.size())
    os << "  ... " << c.flips.size() - shown << " more (--format json lists all)\n";
  const auto list = [&](const char* title, const std::vector<ScenarioDelta>& v) {
    os << "\n" << title << "\n";
    if (v.empty()) os << "  (none)\n";
    for (const ScenarioDelta& d : v) {
      std::snprintf(buf, sizeof buf, "  %-32s %s -> %s  %s\n", d.scenario.c_str(),
                    Fixed(d.base).c_str(), Fixed(d.next).c_str(), Signed(d.delta).c_str());
      os << buf;
    }
  };
  list("top regressions (scenario score)", c.regressions);
  list("top improvements (scenario score)", c.improvements);
  return os.str();
}

std::string ComparisonMarkdown(const Comparison& c) {
  std::ostringstream os;
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(c.version);
  os << "### " << ScoreName(c) << ": `" << c.new_name << "` (" << c.new_planner << ") vs `"
     << c.base_name << "` (" << c.base_planner << ")\n\n";
  os << "**" << VerdictLine(c) << ".**\n\n";
  os << "| | BASE | NEW | delta | " << Percent(c.resample.level)
     << " CI | p |\n|---|---|---|---|---|---|\n";
  os << "| " << ScoreName(c) << " | " << Fixed(c.score.base) << " | " << Fixed(c.score.next)
     << " | " << Signed(c.score.delta) << " | " << Ci(c.score) << " | " << PValue(c.score)
     << " |\n\n";
  os << info.name << ", " << c.mode << ", " << c.scenarios << " scenarios, " << c.paired_scenes
     << " scenes, " << c.resample.resamples << " scenario resamples (seed " << c.resample.seed
     << ").\n";
  for (const std::string& d : c.option_differences) os << "\n- option differs: " << d;
  for (const std::string& e : c.excluded) os << "\n- excluded: " << e;
  os << "\n\n| sub-metric |";
  const std::vector<Section> sections = Sections(c);
  for (Section s : sections) os << " " << SectionTitle(s, c.mode) << " |";
  os << "\n|---|";
  for (size_t i = 0; i < sections.size(); ++i) os << "---|";
  os << "\n";
  for (int k = 0; k < info.num_columns; ++k) {
    os << "| " << info.columns[static_cast<size_t>(k)].header << " |";
    for (Section s : sections)
      for (const MetricDelta& m : c.metrics)
        if (m.section == s && m.key == info.columns[static_cast<size_t>(k)].key)
          os << " " << Signed(m.delta.delta) << " " << Ci(m.delta) << " |";
    os << "\n";
  }
  if (!c.tags.empty()) {
    os << "\n| tag | scenarios | BASE | NEW | delta | CI |\n|---|---|---|---|---|---|\n";
    for (const TagDelta& t : c.tags)
      os << "| " << t.tag << " | " << t.scenarios << " | " << Fixed(t.delta.base) << " | "
         << Fixed(t.delta.next) << " | " << Signed(t.delta.delta) << " | " << Ci(t.delta) << " |\n";
  }
  if (c.plans) os << "\n" << PlanChangesLine(*c.plans) << ".\n";
  os << "\n" << c.flips.size() << " scenes flipped a multiplicative sub-metric";
  if (!c.flips.empty()) {
    os << ":\n\n| scene | stage | weight | flipped | BASE | NEW |\n|---|---|---|---|---|---|\n";
    for (size_t i = 0; i < std::min<size_t>(c.flips.size(), 20); ++i) {
      const SceneFlip& f = c.flips[i];
      os << "| `" << f.token << "` | " << f.stage << " | " << Fixed(f.weight, 3) << " | "
         << (f.regression ? "fails " : "passes ") << Join(f.metrics, ", ") << " | "
         << Fixed(f.base.epdms, 3) << " | " << Fixed(f.next.epdms, 3) << " |\n";
    }
  } else {
    os << ".\n";
  }
  return os.str();
}

ordered_json ComparisonJson(const Comparison& c) {
  ordered_json j;
  j["base"] = {{"run", c.base_name}, {"planner", c.base_planner}};
  j["new"] = {{"run", c.new_name}, {"planner", c.new_planner}};
  j["metric"] = metrics::VersionInfo(c.version).name;
  j["mode"] = c.mode;
  j["resamples"] = c.resample.resamples;
  j["seed"] = c.resample.seed;
  j["level"] = c.resample.level;
  j["option_differences"] = c.option_differences;
  j["excluded"] = c.excluded;
  j["scenarios"] = c.scenarios;
  j["paired_scenes"] = c.paired_scenes;
  j["score"] = DeltaJson(c.score);
  j["verdict"] = c.verdict;
  ordered_json sections;
  for (const MetricDelta& m : c.metrics)
    sections[SectionKey(m.section)][m.key] = DeltaJson(m.delta);
  j["metrics"] = sections;
  ordered_json tags = ordered_json::array();
  for (const TagDelta& t : c.tags) {
    ordered_json x = {{"tag", t.tag}, {"scenarios", t.scenarios}};
    x.update(DeltaJson(t.delta));
    tags.push_back(x);
  }
  j["tags"] = tags;
  ordered_json flips = ordered_json::array();
  for (const SceneFlip& f : c.flips)
    flips.push_back({{"token", f.token},
                     {"scenario", f.scenario},
                     {"stage", f.stage},
                     {"weight", f.weight},
                     {"flipped", f.metrics},
                     {"regression", f.regression},
                     {"base", ScoresJson(f.base, c.version)},
                     {"new", ScoresJson(f.next, c.version)}});
  j["flips"] = flips;
  j["plans"] =
      c.plans
          ? ordered_json{{"scenes", c.plans->scenes},
                         {"changed", c.plans->changed},
                         {"rate", c.plans->rate()},
                         {"mean_displacement_m", c.plans->mean_displacement_m},
                         {"mean_endpoint_displacement_m", c.plans->mean_endpoint_displacement_m}}
          : ordered_json(nullptr);
  const auto scen = [](const std::vector<ScenarioDelta>& v) {
    ordered_json a = ordered_json::array();
    for (const ScenarioDelta& d : v)
      a.push_back(
          {{"scenario", d.scenario}, {"base", d.base}, {"new", d.next}, {"delta", d.delta}});
    return a;
  };
  j["regressions"] = scen(c.regressions);
  j["improvements"] = scen(c.improvements);
  j["per_scenario"] = scen(c.per_scenario);
  return j;
}

}  // namespace gtrs::bench::results
