// `gtrs-bench sweep` on fake worlds: the settings of an axis, one results
// folder per setting equal to a run of its own, and the curve against the
// clean setting.

#include "bench/sweep_command.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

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

class Sweep : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    static const bool registered = [] {
      RegisterPlanner("rotation-shy", [] { return std::make_unique<RotationShy>(); });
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
  testing::ExpectInputError([&] { SweepSettings(a); }, "sweep", {"exactly one axis", "got 2"});
  SweepArgs bad;
  bad.roll = "1,x";
  testing::ExpectInputError([&] { SweepSettings(bad); }, "--roll", {"not a number: 'x'"});
  bad.roll = "0:10:-1";
  testing::ExpectInputError([&] { SweepSettings(bad); }, "--roll", {"FROM:TO:STEP"});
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

}  // namespace
}  // namespace gtrs::bench
