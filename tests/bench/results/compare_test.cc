// `compare` on hand-made run pairs (exact deltas, flips, refusals, cluster
// resampling) and on whole runs of fake worlds (its scores are the runs'
// own, in two-stage, closed-loop and multi-version runs).

#include "bench/results/compare.h"

#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <sstream>

#include "bench/results/report_html.h"
#include "bench/run_command.h"
#include "metrics/metric_version.h"
#include "tests/support/fake_suite.h"
#include "tests/support/test_support.h"

namespace gtrs::bench::results {
namespace {

using metrics::MetricScores;

MetricScores Pass(double ep = 1.0) {
  MetricScores s;
  s.nc = s.dac = s.ddc = s.tlc = s.ttc = s.lk = s.hc = 1.0;
  s.ep = ep;
  s.ec = 1.0;
  s.epdms = metrics::CombineForVersion(s, metrics::MetricVersion::kEpdms);
  return s;
}

// Scores of one scenario's six scenes: b, a, and follow-ups 0 and 1 of each.
struct HandScenario {
  std::string name;
  std::vector<std::string> tags;
  MetricScores b = Pass(), a = Pass();
  MetricScores f_prev[2] = {Pass(), Pass()}, f_now[2] = {Pass(), Pass()};
  double w_prev[2] = {0.75, 0.25}, w_now[2] = {0.5, 0.5};
};

MetricScores Fix(MetricScores s) {
  s.epdms = metrics::CombineForVersion(s, metrics::MetricVersion::kEpdms);
  return s;
}

// A two-stage results folder with these scenes; its summary's EPDMS is
// computed here from the groups (independently of run_scores.cc).
RunFolder HandRun(const std::vector<HandScenario>& scenarios, const std::string& planner = "base") {
  RunFolder run;
  run.manifest["suite"] = {{"name", "hand"}, {"hash", "abc"}};
  run.manifest["planner"] = {{"name", planner}};
  run.manifest["options"] = {{"mode", "two-stage"}, {"traffic", "reactive"}, {"jobs", 2}};
  run.manifest["tags"] = nlohmann::ordered_json::object();
  std::vector<metrics::TwoStageGroup> groups;
  for (const HandScenario& h : scenarios) {
    run.manifest["tags"][h.name] = h.tags;
    const std::string a = h.name + "/a";
    const auto row = [&](const std::string& token, int stage, double w, const MetricScores& s) {
      sim::SceneRow r;
      r.token = token;
      r.scenario = h.name;
      r.stage = stage;
      r.group = a;
      r.weight = w;
      r.scores = Fix(s);
      run.scenes.push_back(r);
    };
    row(h.name + "/b", 1, 1.0, h.b);
    row(a, 1, 1.0, h.a);
    metrics::TwoStageGroup g;
    g.token = a;
    g.now = Fix(h.a);
    g.previous = Fix(h.b);
    for (int i = 0; i < 2; ++i) {
      const std::string f = h.name + "/f" + std::to_string(i);
      row(f + "/prev", 2, h.w_prev[i], h.f_prev[i]);
      row(f + "/now", 2, h.w_now[i], h.f_now[i]);
      g.followups_previous.push_back({f + "/prev", Fix(h.f_prev[i]), {}});
      g.followups_now.push_back({f + "/now", Fix(h.f_now[i]), {}});
      g.recorded_weights_previous.push_back(h.w_prev[i]);
      g.recorded_weights_now.push_back(h.w_now[i]);
    }
    groups.push_back(g);
  }
  run.summary["scenes"] = run.scenes.size();
  run.summary["harness_failures"] = nlohmann::ordered_json::array();
  run.summary["epdms"] = metrics::AggregateTwoStage(groups).combined[metrics::Metric::kEpdms];
  return run;
}

std::vector<HandScenario> Base() {
  std::vector<HandScenario> v;
  for (int i = 0; i < 4; ++i) {
    HandScenario h;
    h.name = "s" + std::to_string(i);
    h.tags = {i % 2 ? "odd" : "even", "all"};
    h.a = Pass(0.6 + 0.1 * i);
    h.f_now[0] = Pass(0.5 + 0.05 * i);
    v.push_back(h);
  }
  return v;
}

TEST(Compare, ARunWithItselfIsExactlyZeroWithNoFlips) {
  const NamedRun r{"r", HandRun(Base())};
  const Comparison c = CompareRuns(r, r, CompareOptions{});
  EXPECT_EQ(c.score.base, r.run.summary["epdms"].get<double>());
  EXPECT_EQ(c.score.delta, 0.0);
  EXPECT_EQ(c.score.ci_low, 0.0);
  EXPECT_EQ(c.score.ci_high, 0.0);
  EXPECT_EQ(c.score.p_value, 1.0);
  EXPECT_EQ(c.verdict, "no difference detected");
  EXPECT_TRUE(c.flips.empty());
  EXPECT_EQ(c.metrics.size(), 3u * 10u);  // three sections, ten columns
  for (const MetricDelta& m : c.metrics) EXPECT_EQ(m.delta.delta, 0.0) << m.key;
  EXPECT_EQ(c.scenarios, 4);
  EXPECT_EQ(c.paired_scenes, 24);
  EXPECT_TRUE(c.regressions.empty());
  EXPECT_TRUE(c.improvements.empty());
}

TEST(Compare, FlipsAreFoundAndListedByTheirWeightInTheScore) {
  std::vector<HandScenario> next = Base();
  next[1].a.dac = 0.0;          // stage 1: weight 1, a regression
  next[2].f_now[1].nc = 0.0;    // stage 2, endpoint weight 0.5
  next[3].f_prev[1].tlc = 0.0;  // stage 2, endpoint weight 0.25
  std::vector<HandScenario> base = Base();
  base[0].f_prev[0].ddc = 0.0;  // BASE failed here, NEW passes: weight 0.75
  const Comparison c =
      CompareRuns({"b", HandRun(base)}, {"n", HandRun(next, "new")}, CompareOptions{});
  ASSERT_EQ(c.flips.size(), 4u);
  EXPECT_EQ(c.flips[0].token, "s1/a");
  EXPECT_EQ(c.flips[0].metrics, std::vector<std::string>{"dac"});
  EXPECT_TRUE(c.flips[0].regression);
  EXPECT_EQ(c.flips[0].base.dac, 1.0);
  EXPECT_EQ(c.flips[0].next.dac, 0.0);
  EXPECT_EQ(c.flips[1].token, "s0/f0/prev");
  EXPECT_FALSE(c.flips[1].regression);
  EXPECT_EQ(c.flips[2].token, "s2/f1/now");
  EXPECT_EQ(c.flips[2].weight, 0.5);
  EXPECT_EQ(c.flips[3].token, "s3/f1/prev");
  EXPECT_EQ(c.flips[3].metrics, std::vector<std::string>{"tlc"});
  // The regressions list the scenarios that lost, worst first.
  ASSERT_FALSE(c.regressions.empty());
  EXPECT_EQ(c.regressions.front().scenario, "s1");
  EXPECT_EQ(c.new_planner, "new");
  EXPECT_LT(c.score.delta, 0.0);
}

// Straight 8-pose plans for every scene of RUN, each `dy` to the left.
void AddPlans(RunFolder& run, double dy) {
  for (const sim::SceneRow& r : run.scenes) {
    sim::PlanRecord p;
    p.token = r.token;
    for (int k = 1; k <= 8; ++k) p.plan.poses.push_back({2.0 * k, dy, 0.0});
    run.plans.push_back(p);
  }
}

TEST(Compare, CountsTheStageOnePlansThatChanged) {
  RunFolder base = HandRun(Base()), next = HandRun(Base(), "new");
  EXPECT_FALSE(CompareRuns({"b", base}, {"n", next}, CompareOptions{}).plans)
      << "runs without plans.csv have no plan changes";
  AddPlans(base, 0.0);
  AddPlans(next, 0.0);
  // Scenario s1's /a plan and a stage-2 plan move; only stage 1 counts.
  for (sim::PlanRecord& p : next.plans) {
    if (p.token == "s1/a")
      for (core::Pose2& q : p.plan.poses) q.y += 0.5;
    if (p.token == "s2/f0/now") p.plan.poses.back().x += 3.0;
    if (p.token == "s3/b") p.plan.poses.back().x += 1e-7;  // under 1 um: the same plan
  }
  const Comparison c = CompareRuns({"b", base}, {"n", next}, CompareOptions{});
  ASSERT_TRUE(c.plans);
  EXPECT_EQ(c.plans->scenes, 8);  // b and a of four scenarios
  EXPECT_EQ(c.plans->changed, 1);
  EXPECT_DOUBLE_EQ(c.plans->rate(), 1.0 / 8.0);
  EXPECT_NEAR(c.plans->mean_displacement_m, 0.5 / 8.0, 1e-7);
  EXPECT_NEAR(c.plans->mean_endpoint_displacement_m, 0.5 / 8.0, 1e-7);
  EXPECT_NE(ComparisonText(c).find("1 of 8 stage-1 plans changed (12.5 %)"), std::string::npos);
  EXPECT_NE(ComparisonMarkdown(c).find("1 of 8 stage-1 plans changed"), std::string::npos);
  EXPECT_EQ(ComparisonJson(c)["plans"]["changed"], 1);
  EXPECT_TRUE(
      ComparisonJson(CompareRuns({"b", base}, {"n", HandRun(Base())}, CompareOptions{}))["plans"]
          .is_null());
}

TEST(Compare, ResamplingKeepsEachScenarioWhole) {
  // Two scenarios; only s1 changes, in every one of its six scenes. A
  // resample is {s0,s0}, {s0,s1} or {s1,s1}, so the interval runs from s1's
  // own delta to 0 exactly: no resample splits a scenario's scenes.
  const std::vector<HandScenario> all = Base();
  std::vector<HandScenario> base(all.begin(), all.begin() + 2);
  std::vector<HandScenario> next = base;
  for (MetricScores* s : {&next[1].a, &next[1].b, &next[1].f_now[0], &next[1].f_now[1],
                          &next[1].f_prev[0], &next[1].f_prev[1]})
    s->ep = 0.2;
  const Comparison c = CompareRuns({"b", HandRun(base)}, {"n", HandRun(next)}, CompareOptions{});
  ASSERT_EQ(c.per_scenario.size(), 2u);
  EXPECT_EQ(c.per_scenario[0].delta, 0.0);
  EXPECT_LT(c.per_scenario[1].delta, 0.0);
  EXPECT_EQ(c.score.ci_low, c.per_scenario[1].delta);
  EXPECT_EQ(c.score.ci_high, 0.0);
  EXPECT_EQ(c.verdict, "no difference detected");
}

TEST(Compare, TagsGetTheirOwnIntervals) {
  std::vector<HandScenario> next = Base();
  next[1].a.ep = next[3].a.ep = 0.1;  // the odd ones lose
  const Comparison c = CompareRuns({"b", HandRun(Base())}, {"n", HandRun(next)}, CompareOptions{});
  ASSERT_EQ(c.tags.size(), 3u);  // all, even, odd
  EXPECT_EQ(c.tags[0].tag, "all");
  EXPECT_EQ(c.tags[0].scenarios, 4);
  EXPECT_EQ(c.tags[1].tag, "even");
  EXPECT_EQ(c.tags[1].delta.delta, 0.0);
  EXPECT_EQ(c.tags[2].tag, "odd");
  EXPECT_EQ(c.tags[2].scenarios, 2);
  EXPECT_LT(c.tags[2].delta.delta, 0.0);
  EXPECT_LE(c.tags[2].delta.ci_low, c.tags[2].delta.delta);
}

TEST(Compare, RefusesRunsOfOtherSuitesOptionsOrMetricVersions) {
  const NamedRun base{"b", HandRun(Base())};
  NamedRun other{"n", HandRun(Base())};
  other.run.manifest["suite"]["hash"] = "def";
  testing::ExpectInputError([&] { CompareRuns(base, other, CompareOptions{}); }, "compare",
                            {"suite.hash", "\"abc\" in BASE (b)", "\"def\" in NEW (n)"});

  NamedRun traffic{"n", HandRun(Base())};
  traffic.run.manifest["options"]["traffic"] = "log-replay";
  traffic.run.manifest["options"]["jobs"] = 7;  // worker count is not an evaluation setting
  testing::ExpectInputError([&] { CompareRuns(base, traffic, CompareOptions{}); }, "compare",
                            {"options.traffic", "--allow-option-diff"});
  CompareOptions allow;
  allow.allow_option_diff = true;
  const Comparison c = CompareRuns(base, traffic, allow);
  ASSERT_EQ(c.option_differences.size(), 1u);
  EXPECT_NE(c.option_differences[0].find("options.traffic"), std::string::npos);
  EXPECT_NE(ComparisonText(c).find("option differs: options.traffic"), std::string::npos);

  NamedRun pre{"n", HandRun(Base())};
  for (sim::SceneRow& r : pre.run.scenes) r.metric = metrics::MetricVersion::kEpdmsPre151;
  testing::ExpectInputError([&] { CompareRuns(base, pre, CompareOptions{}); }, "compare",
                            {"navsim-v2-epdms-pre151", "do not compare"});

  NamedRun edited{"n", HandRun(Base())};
  edited.run.scenes[1].scores.epdms = 0.1;  // scenes.csv no longer gives the summary's score
  testing::ExpectInputError([&] { CompareRuns(base, edited, CompareOptions{}); }, "n",
                            {"summary.json records"});
}

TEST(Compare, ScenariosOnlyOneRunEvaluatedAreExcludedAndSaySo) {
  std::vector<HandScenario> fewer = Base();
  fewer.pop_back();
  NamedRun next{"n", HandRun(fewer)};
  next.run.summary["harness_failures"] = {{{"scenario", "s3"}, {"error", "SUMO failed on s3"}}};
  const Comparison c = CompareRuns({"b", HandRun(Base())}, next, CompareOptions{});
  EXPECT_EQ(c.scenarios, 3);
  ASSERT_EQ(c.excluded.size(), 1u);
  EXPECT_EQ(c.excluded[0], "s3: not evaluated in NEW (SUMO failed on s3)");
  EXPECT_EQ(c.score.delta, 0.0);
}

TEST(Compare, OutputsAgreeWithEachOther) {
  std::vector<HandScenario> next = Base();
  next[2].a.dac = 0.0;
  const Comparison c = CompareRuns({"b", HandRun(Base())}, {"n", HandRun(next)}, CompareOptions{});
  const nlohmann::ordered_json j = ComparisonJson(c);
  EXPECT_EQ(j["score"]["delta"].get<double>(), c.score.delta);
  EXPECT_EQ(j["metrics"]["combined"]["dac"]["delta"].get<double>(),
            c.metrics[20 + metrics::Index(metrics::Metric::kDac)].delta.delta);
  EXPECT_EQ(j["flips"].size(), 1u);
  EXPECT_EQ(j["flips"][0]["token"], "s2/a");
  EXPECT_EQ(j["flips"][0]["new"]["dac"], 0.0);
  EXPECT_EQ(j["verdict"], c.verdict);
  const std::string md = ComparisonMarkdown(c);
  EXPECT_NE(md.find("| EPDMS |"), std::string::npos);
  EXPECT_NE(md.find("`s2/a`"), std::string::npos);
}

// The numbers a page shows, by their data-key.
std::map<std::string, std::string> PageNumbers(const std::string& html) {
  std::map<std::string, std::string> out;
  const std::regex cell("data-key=\"([^\"]+)\">([^<]*)<");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), cell); it != std::sregex_iterator();
       ++it)
    out[(*it)[1]] = (*it)[2];
  return out;
}

// The JSON value at a dotted key ("tags.odd.delta": the tag entry named odd).
double JsonAt(const nlohmann::ordered_json& j, const std::string& key) {
  const nlohmann::ordered_json* x = &j;
  std::istringstream parts(key);
  for (std::string p; std::getline(parts, p, '.');) {
    if (x->is_array()) {
      const nlohmann::ordered_json* found = nullptr;
      for (const auto& e : *x)
        if (e.value("tag", "") == p) found = &e;
      x = found ? found : &(*x)[std::stoul(p)];
    } else {
      x = &(*x)[p];
    }
  }
  return x->get<double>();
}

void ExpectSelfContained(const std::string& html) {
  for (const char* external : {"href=", "url(", "<script", "<link", "http"})
    EXPECT_EQ(html.find(external), std::string::npos) << external;
  // Pictures are inlined.
  for (size_t at = html.find("src="); at != std::string::npos; at = html.find("src=", at + 1))
    EXPECT_EQ(html.compare(at, 26, "src=\"data:image/png;base64"), 0) << html.substr(at, 40);
}

TEST(Compare, TheHtmlPageShowsTheJsonsNumbers) {
  std::vector<HandScenario> next = Base();
  next[1].a.ep = next[3].a.ep = 0.1;
  next[2].f_now[1].nc = 0.0;
  const Comparison c = CompareRuns({"b", HandRun(Base())}, {"n", HandRun(next)}, CompareOptions{});
  const nlohmann::ordered_json j = ComparisonJson(c);
  const std::string html = ComparisonHtml(c, {{"s2/f1/now", {1, 2, 3}, {4, 5}}});
  ExpectSelfContained(html);
  EXPECT_NE(html.find("src=\"data:image/png;base64,AQID\""), std::string::npos);
  const auto shown = PageNumbers(html);
  int checked = 0;
  for (const auto& [key, text] : shown) {
    if (key == "verdict") {
      EXPECT_EQ(text, j["verdict"]);
    } else if (key == "flips.count") {
      EXPECT_EQ(std::stoul(text), j["flips"].size());
    } else {
      EXPECT_NEAR(std::stod(text), JsonAt(j, key), 5.1e-5) << key;
    }
    ++checked;
  }
  // Score, 30 sub-metric cells of three numbers, three tags of five, the lists.
  EXPECT_GT(checked, 100);
  EXPECT_TRUE(shown.count("tags.odd.ci_low"));
  EXPECT_TRUE(shown.count("metrics.stage_two.nc.delta"));
  EXPECT_TRUE(shown.count("regressions.0.delta"));
  EXPECT_NE(html.find("<svg"), std::string::npos);
}

// Whole runs of the fake suite: compare's scores are each run's own.
class CompareRunsOfASuite : public testing::TempDirTest {
 protected:
  NamedRun Run(const std::string& name, RunArgs args) {
    args.progress = false;
    args.out_dir = Temp(name);
    std::ostringstream out, progress;
    RunSuite(args, scenario_suite, testing::FakeSuiteFactory(), out, progress);
    return {name, ReadRunFolder(Temp(name))};
  }
  scenarios::Suite scenario_suite = testing::FakeSuite();
};

TEST_F(CompareRunsOfASuite, TwoStageScoresAreTheRunsOwn) {
  RunArgs a, b;
  b.planner = "constant-velocity";
  const NamedRun pdm = Run("pdm", a), cv = Run("cv", b);
  const Comparison c = CompareRuns(pdm, cv, CompareOptions{});
  EXPECT_EQ(c.score.base, pdm.run.summary["epdms"].get<double>());
  EXPECT_EQ(c.score.next, cv.run.summary["epdms"].get<double>());
  EXPECT_EQ(c.scenarios, 3);  // s3 is a harness failure in both
  EXPECT_TRUE(c.excluded.empty());
  for (const MetricDelta& m : c.metrics)
    if (m.section == Section::kStageOne)
      EXPECT_EQ(m.delta.base, pdm.run.summary["stage_one"][m.key].get<double>()) << m.key;
  ASSERT_FALSE(c.tags.empty());
  EXPECT_EQ(c.tags[0].tag, "even");
  EXPECT_EQ(c.tags[0].scenarios, 2);
}

TEST_F(CompareRunsOfASuite, TheRunReportShowsTheSummarysNumbers) {
  const NamedRun pdm = Run("pdm", RunArgs{});
  RunReport r;
  r.name = "pdm";
  r.scores = ScoreRun(pdm.run, metrics::MetricVersion::kEpdms, "pdm");
  const std::string html = RunHtml(pdm.run, r);
  ExpectSelfContained(html);
  const auto shown = PageNumbers(html);
  EXPECT_NEAR(std::stod(shown.at("score")), pdm.run.summary["epdms"].get<double>(), 5.1e-5);
  EXPECT_LE(std::stod(shown.at("score.ci_low")), std::stod(shown.at("score")));
  for (const char* section : {"stage_one", "stage_two", "combined"})
    for (const char* m : {"nc", "dac", "ep", "epdms"})
      EXPECT_NEAR(std::stod(shown.at(std::string(section) + "." + m)),
                  pdm.run.summary[section][m].get<double>(), 5.1e-5)
          << section << "." << m;
  EXPECT_TRUE(shown.count("tags.even"));
  EXPECT_TRUE(shown.count("weakest.0"));
}

TEST_F(CompareRunsOfASuite, ClosedLoopComparesTheMeanOverPlans) {
  for (auto& s : scenario_suite.scenarios) s.duration_s = 3.0;
  RunArgs a;
  a.mode = "closed-loop";
  RunArgs b = a;
  b.planner = "constant-velocity";
  const NamedRun pdm = Run("pdm", a), cv = Run("cv", b);
  const Comparison c = CompareRuns(pdm, cv, CompareOptions{});
  EXPECT_EQ(c.mode, "closed-loop");
  EXPECT_EQ(c.score.base, pdm.run.summary["epdms"].get<double>());
  EXPECT_EQ(c.score.next, cv.run.summary["epdms"].get<double>());
  EXPECT_EQ(c.metrics.size(), 10u);  // one section: per plan
  EXPECT_EQ(CompareRuns(pdm, pdm, CompareOptions{}).score.delta, 0.0);
  // Two-stage against closed loop differ in options.mode and are refused.
  const NamedRun two = Run("two", RunArgs{});
  EXPECT_THROW(CompareRuns(two, cv, CompareOptions{}), core::InputError);
}

TEST_F(CompareRunsOfASuite, RunsWithSeveralVersionsCompareTheOneAsked) {
  RunArgs both;
  both.metric = "navsim-v2-epdms,navsim-v1-pdms";
  const NamedRun x = Run("both", both), y = Run("epdms", RunArgs{});
  CompareOptions v1;
  v1.metric = metrics::MetricVersion::kPdmsV1;
  const Comparison c = CompareRuns(x, x, v1);
  EXPECT_EQ(c.score.base, x.run.summary["versions"][1]["epdms"].get<double>());
  EXPECT_EQ(c.metrics.size(), 7u);  // PDMS: one section; NC, DAC, DDC, EP, TTC, C and PDMS
  testing::ExpectInputError([&] { CompareRuns(x, y, v1); }, "compare",
                            {"navsim-v1-pdms", "not in both"});
  // By default BASE's first version, which both have.
  EXPECT_EQ(CompareRuns(x, y, CompareOptions{}).version, metrics::MetricVersion::kEpdms);
}

}  // namespace
}  // namespace gtrs::bench::results
