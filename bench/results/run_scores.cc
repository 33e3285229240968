#include "bench/results/run_scores.h"

#include <map>

#include "core/error.h"

namespace gtrs::bench::results {

namespace {

using metrics::MetricRow;
using metrics::MetricScores;

void Add(MetricRow& into, const MetricRow& row) {
  for (int k = 0; k < MetricRow::kSize; ++k) into[k] += row[k];
}

// The row of a stage-1 scene as the version's mean takes it.
MetricRow VersionRow(MetricScores s, metrics::MetricVersion version) {
  if (!metrics::VersionInfo(version).extended_comfort) s.ec = 0.0;  // not the version's column
  return metrics::ToRow(s);
}

// The score summary.json records for `version`, or null.
nlohmann::ordered_json RecordedScore(const RunFolder& run, metrics::MetricVersion version) {
  const std::string name = metrics::VersionInfo(version).name;
  if (run.summary.contains("versions"))
    for (const auto& v : run.summary["versions"])
      if (v.value("metric", "") == name) return v.value("epdms", nlohmann::ordered_json());
  return run.summary.value("epdms", nlohmann::ordered_json());
}

// Two-stage groups of one scenario, in row order: b and a (stage 1, a's
// token is the group), then the follow-ups, "/prev" and "/now" by token.
std::vector<metrics::TwoStageGroup> ScenarioGroups(const std::vector<const sim::SceneRow*>& rows,
                                                   const std::string& where) {
  std::vector<metrics::TwoStageGroup> groups;
  std::map<std::string, size_t> index;
  const auto ends_with = [](const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
  };
  for (const sim::SceneRow* r : rows) {
    auto [it, fresh] = index.emplace(r->group, groups.size());
    if (fresh) {
      groups.emplace_back();
      groups.back().token = r->group;
    }
    metrics::TwoStageGroup& g = groups[it->second];
    const std::string at = where + ": scene " + r->token;
    if (r->stage == 1) {
      (r->token == r->group ? g.now : g.previous) = r->scores;
    } else if (ends_with(r->token, "/now")) {
      g.followups_now.push_back({r->token, r->scores, {}});
      g.recorded_weights_now.push_back(r->weight);
    } else if (ends_with(r->token, "/prev")) {
      g.followups_previous.push_back({r->token, r->scores, {}});
      g.recorded_weights_previous.push_back(r->weight);
    } else {
      throw core::InputError(at, "a stage-2 scene whose token ends in neither /now nor /prev");
    }
  }
  return groups;
}

}  // namespace

const char* SectionKey(Section s) {
  switch (s) {
    case Section::kStageOne:
      return "stage_one";
    case Section::kStageTwo:
      return "stage_two";
    case Section::kCombined:
      return "combined";
  }
  return "?";
}

const char* SectionTitle(Section s, const std::string& mode) {
  if (mode == "closed-loop") return "per plan";
  switch (s) {
    case Section::kStageOne:
      return "stage 1";
    case Section::kStageTwo:
      return "stage 2";
    case Section::kCombined:
      return "combined";
  }
  return "?";
}

std::vector<metrics::MetricVersion> RowVersions(const RunFolder& run) {
  std::vector<metrics::MetricVersion> out;
  for (const sim::SceneRow& r : run.scenes) {
    if (!out.empty() && r.scenario != run.scenes.front().scenario) break;
    bool seen = false;
    for (metrics::MetricVersion v : out) seen = seen || v == r.metric;
    if (!seen) out.push_back(r.metric);
  }
  return out;
}

MetricRow SectionMean(const std::vector<ScenarioScores>& scenarios, const std::vector<int>& indices,
                      Section section) {
  const int s = static_cast<int>(section);
  MetricRow sum;
  double count = 0.0;
  for (int i : indices) {
    Add(sum, scenarios[static_cast<size_t>(i)].sum[s]);
    count += scenarios[static_cast<size_t>(i)].count[s];
  }
  if (count > 0)
    for (int k = 0; k < MetricRow::kSize; ++k) sum[k] /= count;
  return sum;
}

RunScores ScoreRun(const RunFolder& run, metrics::MetricVersion version, const std::string& where) {
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(version);
  RunScores out;
  out.version = version;
  out.mode = run.manifest["options"].value("mode", "two-stage");
  const bool closed = out.mode == "closed-loop";
  out.two_stage = info.two_stage && !closed;
  out.final_section = out.two_stage ? Section::kCombined : Section::kStageOne;

  // The version's rows, by scenario in run order.
  std::vector<std::pair<std::string, std::vector<const sim::SceneRow*>>> by_scenario;
  for (const sim::SceneRow& r : run.scenes) {
    if (r.metric != version) continue;
    if (by_scenario.empty() || by_scenario.back().first != r.scenario)
      by_scenario.push_back({r.scenario, {}});
    by_scenario.back().second.push_back(&r);
  }
  core::Require(!by_scenario.empty(), where,
                std::string("holds no scenes scored with ") + info.name);

  std::vector<metrics::TwoStageGroup> all_groups;
  MetricRow plan_sum;
  double plans = 0.0;
  for (const auto& [name, rows] : by_scenario) {
    ScenarioScores sc;
    sc.scenario = name;
    if (run.manifest.contains("tags") && run.manifest["tags"].contains(name))
      for (const auto& t : run.manifest["tags"][name])
        if (t.is_string()) sc.tags.push_back(t.get<std::string>());
    const auto one = static_cast<size_t>(Section::kStageOne);
    if (closed) {
      for (const sim::SceneRow* r : rows) {
        MetricScores s = r->scores;
        if (!s.ec) s.ec = 1.0;  // the first plan has no predecessor, as the summary counts it
        const MetricRow m = metrics::ToRow(s);
        Add(sc.sum[one], m);
        Add(plan_sum, m);
        sc.count[one] += 1.0;
        plans += 1.0;
      }
      out.scenarios.push_back(std::move(sc));
      continue;
    }
    std::vector<metrics::TwoStageGroup> groups = ScenarioGroups(rows, where);
    if (out.two_stage) {
      // As `run` aggregates: groups without follow-ups do not count.
      std::erase_if(groups,
                    [](const metrics::TwoStageGroup& g) { return g.followups_now.empty(); });
      if (groups.empty()) continue;
      const metrics::TwoStageResult agg = metrics::AggregateTwoStage(groups);
      for (size_t i = 0; i < groups.size(); ++i) {
        const metrics::GroupResult& g = agg.groups[i];
        Add(sc.sum[one], metrics::ToRow(groups[i].now));
        Add(sc.sum[one], metrics::ToRow(groups[i].previous));
        Add(sc.sum[static_cast<size_t>(Section::kStageTwo)], g.stage_two_now);
        Add(sc.sum[static_cast<size_t>(Section::kStageTwo)], g.stage_two_previous);
        Add(sc.sum[static_cast<size_t>(Section::kCombined)], g.combined);
      }
      sc.count[one] = sc.count[static_cast<size_t>(Section::kStageTwo)] =
          2.0 * static_cast<double>(groups.size());
      sc.count[static_cast<size_t>(Section::kCombined)] = static_cast<double>(groups.size());
    } else {
      for (const metrics::TwoStageGroup& g : groups) {
        Add(sc.sum[one], VersionRow(g.now, version));
        Add(sc.sum[one], VersionRow(g.previous, version));
      }
      sc.count[one] = 2.0 * static_cast<double>(groups.size());
    }
    all_groups.insert(all_groups.end(), groups.begin(), groups.end());
    out.scenarios.push_back(std::move(sc));
  }
  core::Require(!out.scenarios.empty(), where,
                std::string("holds no scenario scored in two stages with ") + info.name);

  // The aggregate exactly as `run` computed it, and a check against the
  // summary: a folder whose rows do not give its own score is refused.
  if (closed) {
    for (int k = 0; k < MetricRow::kSize; ++k) plan_sum[k] /= plans;
    out.aggregate[0] = plan_sum;
  } else if (out.two_stage) {
    const metrics::TwoStageResult agg = metrics::AggregateTwoStage(all_groups);
    out.aggregate = {agg.stage_one, agg.stage_two, agg.combined};
  } else {
    out.aggregate[0] = metrics::AggregateStageOne(all_groups, version);
  }
  out.score = out.aggregate[static_cast<size_t>(out.final_section)][metrics::Metric::kEpdms];
  const nlohmann::ordered_json recorded = RecordedScore(run, version);
  core::Require(recorded.is_number() && recorded.get<double>() == out.score, where,
                std::string("its scenes.csv gives ") + info.name + " " + std::to_string(out.score) +
                    " but summary.json records " + recorded.dump() +
                    " (edited or from another run?)");
  return out;
}

}  // namespace gtrs::bench::results
