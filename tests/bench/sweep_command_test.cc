// `gtrs-bench sweep` on fake worlds: the settings of an axis, one results
// folder per setting equal to a run of its own, and the curve against the
// clean setting.

#include "bench/sweep_command.h"

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/compare_command.h"
#include "planner/constant_velocity.h"
#include "tests/support/fake_suite.h"
#include "tests/support/test_support.h"

namespace gtrs::bench {
namespace {

using testing::Read;

// Drives slower the more its rig is turned: a camera planner whose score
// depends on the views' rotation.
class RotationShy : public planner::Planner {
 public:
  std::string name() const override { return "rotation-shy"; }
  bool needs_cameras() const override { return true; }
  core::Trajectory Plan(const planner::PlannerInput& in) override {
    core::Trajectory t = cv_.Plan(in);
    const double f = 1.0 - std::min(0.9, std::abs(in.cameras->rotation_deg) / 40.0);
    for (core::Pose2& p : t.poses) p.x *= f;
    return t;
  }

 private:
  planner::ConstantVelocityPlanner cv_;
};

// Drives slower the darker its front view: a planner that sees dirt.
class DarkShy : public planner::Planner {
 public:
  std::string name() const override { return "dark-shy"; }
  bool needs_cameras() const override { return true; }
  core::Trajectory Plan(const planner::PlannerInput& in) override {
    core::Trajectory t = cv_.Plan(in);
    double sum = 0.0;
    for (uint8_t v : in.cameras->front.rgb) sum += v;
    const double mean = sum / static_cast<double>(in.cameras->front.rgb.size()) / 255.0;
    const double f = std::clamp(2.0 * mean, 0.1, 1.0);
    for (core::Pose2& p : t.poses) p.x *= f;
    return t;
  }

 private:
  planner::ConstantVelocityPlanner cv_;
};

class Sweep : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    static const bool registered = [] {
      RegisterPlanner("rotation-shy", [] { return std::make_unique<RotationShy>(); });
      RegisterPlanner("dark-shy", [] { return std::make_unique<DarkShy>(); });
      return true;
    }();
    (void)registered;
  }
};

TEST_F(Sweep, SettingsOfAnAxisGetTheirCleanReference) {
  SweepArgs a;
  a.rotation = "10:30:10";
  std::vector<SweepSetting> s = SweepSettings(a);
  ASSERT_EQ(s.size(), 4u);  // 0 added
  EXPECT_EQ(s[0].label, "rotation_0");
  EXPECT_TRUE(s[0].clean);
  EXPECT_EQ(s[3].label, "rotation_30");
  EXPECT_EQ(s[3].views.rotation_deg, 30.0);
  a.rotation.clear();
  a.degrade = "gauss:sigma=5;jpeg:quality=20";
  s = SweepSettings(a);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].label, "degrade_suite");
  EXPECT_EQ(s[2].views.degrade, "jpeg:quality=20");
  a.pitch = "1,2";
  a.roll = "3";
  testing::ExpectInputError([&] { SweepSettings(a); }, "sweep", {"or two for a grid", "got 3"});
  testing::ExpectInputError([&] { SweepSettings(SweepArgs{}); }, "sweep", {"got 0"});
  SweepArgs bad;
  bad.roll = "1,x";
  testing::ExpectInputError([&] { SweepSettings(bad); }, "--roll", {"not a number: 'x'"});
  bad.roll = "0:10:-1";
  testing::ExpectInputError([&] { SweepSettings(bad); }, "--roll", {"FROM:TO:STEP"});
}

TEST_F(Sweep, TwoAxesMakeAGridWithTheSecondVaryingSlowest) {
  SweepArgs a;
  a.rotation = "10";
  a.pitch = "5";
  const std::vector<SweepSetting> s = SweepSettings(a);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].label, "rotation_0_pitch_0");
  EXPECT_TRUE(s[0].clean);
  EXPECT_EQ(s[1].label, "rotation_10_pitch_0");
  EXPECT_FALSE(s[1].clean);
  EXPECT_EQ(s[3].label, "rotation_10_pitch_5");
  EXPECT_EQ(s[3].views.rotation_deg, 10.0);
  EXPECT_EQ(s[3].views.pitch_deg, 5.0);
  EXPECT_EQ(s[3].x, "10");
  EXPECT_EQ(s[3].series, "pitch 5");
  EXPECT_EQ(SweepAxisNames(a), (std::vector<std::string>{"rotation", "pitch"}));
  a.pitch.clear();
  a.degrade_suite = "standard";
  a.run.suite_path = std::string(GTRS_SOURCE_DIR) + "/scenarios/suites/default.json";
  testing::ExpectInputError([&] { SweepSettings(a); }, "--degrade-suite", {"cannot form a grid"});
}

TEST_F(Sweep, OpenLoopScoresTheStageOneScenesOfTheExpertsDriveOnly) {
  SweepArgs args;
  args.run.progress = false;
  args.run.planner = "rotation-shy";
  args.run.mode = "open-loop";
  args.run.out_dir = Temp("sweep");
  args.rotation = "20";
  args.roll = "5";
  args.resample.resamples = 200;
  std::ostringstream out, progress;
  RunSweep(args, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
  RunArgs one = args.run;
  one.views.rotation_deg = 20.0;
  one.views.roll_deg = 5.0;
  one.out_dir = Temp("alone");
  RunSuite(one, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
  for (const char* f : {"scenes.csv", "summary.json", "manifest.json"})
    EXPECT_EQ(Read(Temp(std::string("sweep/rotation_20_roll_5/") + f)),
              Read(Temp(std::string("alone/") + f)))
        << f;
  const auto manifest = nlohmann::json::parse(Read(Temp("alone/manifest.json")));
  EXPECT_EQ(manifest["options"]["traffic"], "log-replay");
  const std::string scenes = Read(Temp("alone/scenes.csv"));
  EXPECT_EQ(scenes.find("/f0/"), std::string::npos);  // no stage-2 scenes
  EXPECT_NE(scenes.find("navsim-v2-epdms-one-stage"), std::string::npos);
  const auto sweep = nlohmann::json::parse(Read(Temp("sweep/sweep.json")));
  EXPECT_EQ(sweep["mode"], "open-loop");
  EXPECT_EQ(sweep["axes"], (nlohmann::json{"rotation", "roll"}));
  ASSERT_EQ(sweep["results"].size(), 4u);
  EXPECT_EQ(sweep["results"][3]["series"], "roll 5");
  EXPECT_NE(sweep["results"][3]["delta"].get<double>(), 0.0);
  // One curve per roll value, the rotation on x.
  const std::string svg = Read(Temp("sweep/sweep_epdms.svg"));
  EXPECT_NE(svg.find("roll 5"), std::string::npos);
  EXPECT_NE(svg.find("one curve per roll"), std::string::npos);
  RunArgs bad = one;
  bad.metric = "navsim-v2-epdms-pre151";
  testing::ExpectInputError(
      [&] { RunSuite(bad, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress); },
      "--metric", {"open-loop scores with navsim-v2-epdms-one-stage"});
}

TEST_F(Sweep, EachSettingIsARunOfItsOwnAndTheCurveComparesWithTheClean) {
  SweepArgs args;
  args.run.progress = false;
  args.run.planner = "rotation-shy";
  args.run.out_dir = Temp("sweep");
  args.rotation = "-20,20";
  args.resample.resamples = 500;
  std::ostringstream out, progress;
  EXPECT_EQ(RunSweep(args, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress),
            Temp("sweep"));
  RunArgs one = args.run;
  one.views.rotation_deg = 20.0;
  one.out_dir = Temp("alone");
  RunSuite(one, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
  for (const char* f : {"scenes.csv", "summary.json", "manifest.json"})
    EXPECT_EQ(Read(Temp(std::string("sweep/rotation_20/") + f)),
              Read(Temp(std::string("alone/") + f)))
        << f;
  const auto sweep = nlohmann::json::parse(Read(Temp("sweep/sweep.json")));
  EXPECT_EQ(sweep["axis"], "rotation");
  EXPECT_EQ(sweep["clean"], "rotation_0");
  ASSERT_EQ(sweep["results"].size(), 3u);
  const auto& clean = sweep["results"][1];  // -20, 0, 20: settings in the curve's order
  EXPECT_EQ(clean["setting"], "rotation_0");
  EXPECT_EQ(clean["delta"], 0.0);
  const auto summary = nlohmann::json::parse(Read(Temp("alone/summary.json")));
  const auto& turned = sweep["results"][2];
  EXPECT_EQ(turned["setting"], "rotation_20");
  EXPECT_EQ(turned["score"], summary["epdms"]);
  EXPECT_DOUBLE_EQ(turned["delta"].get<double>(),
                   summary["epdms"].get<double>() - clean["score"].get<double>());
  EXPECT_NE(turned["delta"].get<double>(), 0.0);  // the planner's score follows its views
  EXPECT_LE(turned["ci_low"].get<double>(), turned["delta"].get<double>());
  EXPECT_EQ(turned["metrics"]["epdms"], summary["epdms"]);
  // Decision consistency: with the rig turned every stage-1 plan changed
  // (the planner slows down), against itself none did.
  EXPECT_EQ(clean["decisions"]["flip_rate"], 0.0);
  EXPECT_EQ(clean["decisions"]["mean_displacement_m"], 0.0);
  EXPECT_EQ(turned["decisions"]["scenes"], 3 * 2);  // a and b of the three evaluated scenarios
  EXPECT_EQ(turned["decisions"]["flip_rate"], 1.0);
  EXPECT_GT(turned["decisions"]["mean_displacement_m"].get<double>(), 0.1);
  std::istringstream csv(Read(Temp("sweep/sweep.csv")));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("setting,value,planner,score,delta,ci_low,ci_high,p_value,flip_rate,mean_"
                         "displacement_m,nc,",
                         0),
            0u);
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 3);
  EXPECT_NE(out.str().find("rotation_-20"), std::string::npos);
  // A planner without cameras: refused, unless asked for as a control.
  SweepArgs blind = args;
  blind.run.planner = "constant-velocity";
  blind.run.out_dir = Temp("blind");
  testing::ExpectInputError(
      [&] { RunSweep(blind, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress); },
      "--planner", {"'constant-velocity' takes no camera views", "--allow-blind"});
  blind.allow_blind = true;
  RunSweep(blind, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
  const auto flat = nlohmann::json::parse(Read(Temp("blind/sweep.json")));
  for (const auto& r : flat["results"]) EXPECT_EQ(r["delta"], 0.0) << r["setting"];
  // The curves: the score and each multiplicative sub-metric, no weighted one.
  const std::string svg = Read(Temp("sweep/sweep_epdms.svg"));
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("<polygon"), std::string::npos);  // the interval band
  EXPECT_NE(svg.find(">-20<"), std::string::npos);
  EXPECT_FALSE(Read(Temp("sweep/sweep_dac.svg")).empty());
  EXPECT_TRUE(Read(Temp("sweep/sweep_ep.svg")).empty());
}

TEST_F(Sweep, ACorruptionSetRunsEveryFamilyAndSeverityAndSummarisesThem) {
  const std::string set = Temp("set.json");
  std::ofstream(set) << R"({"format": "gtrs-corruptions/1", "name": "mini", "seed": 5,
    "families": [{"name": "dirt", "severities": ["dirt:count=6:radius=60:opacity=1",
                                                  "dirt:count=20:radius=90:opacity=1"]},
                 {"name": "fog", "severities": ["fog:density=0.2", "fog:density=0.6"]}]})";
  SweepArgs args;
  args.run.progress = false;
  args.run.planner = "dark-shy";
  args.run.out_dir = Temp("sweep");
  args.degrade_suite = set;
  args.resample.resamples = 200;
  const std::vector<SweepSetting> settings = SweepSettings(args);
  ASSERT_EQ(settings.size(), 5u);
  EXPECT_EQ(settings[0].label, "clean");
  EXPECT_TRUE(settings[0].clean);
  EXPECT_EQ(settings[2].label, "dirt_2");
  EXPECT_EQ(settings[2].views.corruption,
            "dirt:count=20:opacity=1:radius=90,seed=5");  // canonical, the set's seed
  std::ostringstream out, progress;
  RunSweep(args, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
  // A setting is the run of `run --corruption SPEC`.
  RunArgs one = args.run;
  one.views.corruption = settings[2].views.corruption;
  one.out_dir = Temp("alone");
  RunSuite(one, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
  for (const char* f : {"scenes.csv", "summary.json", "manifest.json"})
    EXPECT_EQ(Read(Temp(std::string("sweep/dirt_2/") + f)), Read(Temp(std::string("alone/") + f)))
        << f;
  const auto sweep = nlohmann::json::parse(Read(Temp("sweep/sweep.json")));
  EXPECT_EQ(sweep["axis"], "corruption");
  const auto& c = sweep["corruptions"];
  EXPECT_EQ(c["name"], "mini");
  ASSERT_EQ(c["planners"].size(), 1u);
  const auto& p = c["planners"][0];
  const double clean = p["clean"].get<double>();
  const auto scores = p["scores"].get<std::vector<std::vector<double>>>();
  ASSERT_EQ(scores.size(), 2u);
  EXPECT_EQ(sweep["results"][2]["score"].get<double>(), scores[0][1]);
  EXPECT_LT(scores[0][1], clean);  // the planner sees the dirt
  const auto& dirt = p["summary"]["families"][0];
  EXPECT_DOUBLE_EQ(dirt["mean"].get<double>(), (scores[0][0] + scores[0][1]) / 2);
  EXPECT_DOUBLE_EQ(dirt["worst"].get<double>(), std::min(scores[0][0], scores[0][1]));
  EXPECT_TRUE(dirt["ce"].is_null());
  EXPECT_NE(out.str().find("corruptions, dark-shy"), std::string::npos);
  EXPECT_NE(Read(Temp("sweep/corruption.csv")).find("dark-shy,dirt,"), std::string::npos);
  EXPECT_EQ(Read(Temp("sweep/corruption_score.svg")).rfind("<svg", 0), 0u);
  // The sweep's page holds the table's numbers under the JSON's field names.
  const std::string page = Read(Temp("sweep/report.html"));
  char cell[96];
  std::snprintf(cell, sizeof cell, "data-key=\"corruptions.0.dirt.mean\">%.4f<",
                dirt["mean"].get<double>());
  EXPECT_NE(page.find(cell), std::string::npos) << cell;
  std::snprintf(cell, sizeof cell, "data-key=\"results.2.score\">%.4f<", scores[0][1]);
  EXPECT_NE(page.find(cell), std::string::npos) << cell;
  EXPECT_NE(page.find("<svg"), std::string::npos);
  // `gtrs-bench report DIR` redraws it from the folder.
  ReportArgs report;
  report.run = Temp("sweep");
  report.out_path = Temp("redrawn.html");
  EXPECT_EQ(RunReport(report), Temp("redrawn.html"));
  EXPECT_NE(Read(Temp("redrawn.html")).find(cell), std::string::npos);
  // Against itself as the reference: CE 1 and relative CE 1 where it lost anything.
  args.reference = Temp("sweep");
  args.run.out_dir = Temp("again");
  RunSweep(args, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
  const auto again = nlohmann::json::parse(Read(Temp("again/sweep.json")));
  const auto& d2 = again["corruptions"]["planners"][0]["summary"]["families"][0];
  EXPECT_DOUBLE_EQ(d2["ce"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(d2["relative_ce"].get<double>(), 1.0);
  // A reference of another set, or one without --degrade-suite, is refused.
  std::ofstream(set) << R"({"format": "gtrs-corruptions/1", "name": "mini", "seed": 6,
    "families": [{"name": "fog", "severities": ["fog:density=0.2"]}]})";
  args.run.out_dir = Temp("other");
  testing::ExpectInputError(
      [&] { RunSweep(args, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress); },
      "--reference", {"ran corruption set mini v1", "this sweep runs mini v1"});
  SweepArgs rotation;
  rotation.rotation = "10";
  rotation.reference = Temp("sweep");
  testing::ExpectInputError([&] { SweepSettings(rotation); }, "--reference",
                            {"give --degrade-suite too"});
}

// sweep --shard I/N runs every setting on shard I's scenarios; --merge joins
// the shards' settings into the unsharded sweep's folders and curves.
TEST_F(Sweep, ShardsMergeIntoTheUnshardedSweep) {
  SweepArgs args;
  args.run.progress = false;
  args.run.db.clear();
  args.run.planner = "rotation-shy";
  args.rotation = "-20,20";
  args.resample.resamples = 200;
  std::ostringstream out, progress;
  SweepArgs whole = args;
  whole.run.out_dir = Temp("whole");
  RunSweep(whole, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
  std::vector<std::string> shards;
  for (int i = 0; i < 2; ++i) {
    SweepArgs part = args;
    part.run.shard = std::to_string(i) + "/2";
    part.run.out_dir = Temp("shard" + std::to_string(i));
    RunSweep(part, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
    EXPECT_FALSE(std::filesystem::exists(Temp("shard" + std::to_string(i) + "/sweep.json")));
    EXPECT_TRUE(
        std::filesystem::exists(Temp("shard" + std::to_string(i) + "/rotation_20/") + kShardFile));
    shards.push_back(Temp("shard" + std::to_string(i)));
  }
  SweepArgs merged = args;
  merged.run.out_dir = Temp("merged");
  merged.merge = shards;
  RunSweep(merged, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
  EXPECT_EQ(Read(Temp("whole/sweep.csv")), Read(Temp("merged/sweep.csv")));
  for (const char* setting : {"rotation_-20", "rotation_0", "rotation_20"})
    for (const char* f : {"scenes.csv", "plans.csv", "summary.json"})
      EXPECT_EQ(Read(Temp("whole/") + setting + "/" + f), Read(Temp("merged/") + setting + "/" + f))
          << setting << "/" << f;
  // A shard missing, or --merge with --shard: refused.
  merged.merge = {shards[0]};
  merged.run.out_dir = Temp("merged2");
  testing::ExpectInputError(
      [&] { RunSweep(merged, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress); },
      "merge", {"is missing"});
  merged.merge = shards;
  merged.run.shard = "0/2";
  testing::ExpectInputError(
      [&] { RunSweep(merged, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress); },
      "--merge", {"leave out --shard"});
}

TEST_F(Sweep, TakesTheLearnedPlannersFlagsAsRunDoes) {
  // An ensemble, a generator and GTRS-Aug's refined scores in a sweep: the
  // flags parse, and the sweep goes on to the suite file (which is missing).
  CLI::App app;
  AddSweepCommand(app, testing::FakeSuiteFactory());
  const std::string missing = Temp("no_suite.json");
  std::vector<std::string> argv = {"sweep",  "--suite",     missing,      "--planner",
                                   "gtrs-e", "--members",   "a,b",        "--member-weights",
                                   "1,2",    "--generator", "g",          "--proposals",
                                   "3",      "--refined",   "--rotation", "10"};
  std::reverse(argv.begin(), argv.end());
  testing::ExpectInputError([&] { app.parse(argv); }, missing, {});
}

}  // namespace
}  // namespace gtrs::bench
