// `gtrs-bench compare`, `runs` and `import` from the user's side: the real
// binary on results folders of fake-world runs.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/run_command.h"
#include "core/scene.h"
#include "planner/planner.h"
#include "tests/support/fake_suite.h"
#include "tests/support/test_support.h"

namespace gtrs::bench {
namespace {

using testing::Read;

// Stands still: clearly worse than PDM-Closed in every scenario (no progress).
class StandStill : public planner::Planner {
 public:
  std::string name() const override { return "stand-still"; }
  core::Trajectory Plan(const planner::PlannerInput&) override {
    core::Trajectory t;
    t.interval = core::kSceneDt;
    t.poses.assign(core::kHorizonSteps, {0.0, 0.0, 0.0});
    return t;
  }
};

class CompareCli : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    static const bool registered = [] {
      RegisterPlanner("stand-still", [] { return std::make_unique<StandStill>(); });
      return true;
    }();
    (void)registered;
    for (const std::string planner : {"pdm-closed", "stand-still"}) {
      RunArgs args;
      args.progress = false;
      args.planner = planner;
      args.out_dir = Temp(planner);
      args.db = Temp("runs.sqlite");
      std::ostringstream out, progress;
      RunSuite(args, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
      EXPECT_NE(out.str().find("recorded as run "), std::string::npos);
    }
  }
  // Runs gtrs-bench with `args`; returns its exit status.
  int Exec(const std::string& args) {
    const std::string cmd = std::string(GTRS_BENCH_BINARY) + " " + args + " >" + Temp("out.txt") +
                            " 2>" + Temp("err.txt");
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  std::string Out() { return Read(Temp("out.txt")); }
  std::string Err() { return Read(Temp("err.txt")); }
};

TEST_F(CompareCli, ComparesFoldersAndRunIdsAlike) {
  const std::string db = " --db " + Temp("runs.sqlite");
  ASSERT_EQ(Exec("runs" + db), 0) << Err();
  std::istringstream list(Out());
  std::string header, newest, oldest;
  std::getline(list, header);
  std::getline(list, newest);
  std::getline(list, oldest);
  EXPECT_NE(newest.find("stand-still"), std::string::npos);
  const std::string still_id = newest.substr(0, 12), pdm_id = oldest.substr(0, 12);

  ASSERT_EQ(Exec("compare " + Temp("pdm-closed") + " " + Temp("stand-still") +
                 " --format json --resamples 2000"),
            0)
      << Err();
  const auto by_folder = nlohmann::json::parse(Out());
  ASSERT_EQ(Exec("compare " + pdm_id + " " + still_id.substr(0, 8) + db +
                 " --format json --resamples 2000"),
            0)
      << Err();
  const auto by_id = nlohmann::json::parse(Out());
  EXPECT_EQ(by_id["score"], by_folder["score"]);
  EXPECT_EQ(by_id["flips"], by_folder["flips"]);
  EXPECT_EQ(by_id["base"]["run"], pdm_id);
  const auto pdm = nlohmann::json::parse(Read(Temp("pdm-closed/summary.json")));
  EXPECT_EQ(by_folder["score"]["base"], pdm["epdms"]);

  // A CI gate: exit 1 only when NEW is worse beyond the tolerance.
  const double upper = by_folder["score"]["ci_high"].get<double>();
  ASSERT_LT(upper, 0.0);
  EXPECT_EQ(Exec("compare " + pdm_id + " " + still_id + db + " --resamples 2000 --fail-if-worse " +
                 std::to_string(-upper / 2)),
            1);
  EXPECT_NE(Err().find("worse"), std::string::npos);
  EXPECT_EQ(Exec("compare " + pdm_id + " " + still_id + db + " --resamples 2000 --fail-if-worse " +
                 std::to_string(-upper * 2)),
            0);
  // The pages: a comparison's and a run's.
  ASSERT_EQ(
      Exec("compare " + pdm_id + " " + still_id + db + " --resamples 500 --html " + Temp("html")),
      0)
      << Err();
  EXPECT_NE(Read(Temp("html/index.html")).find("data-key=\"score.delta\""), std::string::npos);
  ASSERT_EQ(Exec("report " + pdm_id + db + " --out " + Temp("pdm.html")), 0) << Err();
  EXPECT_NE(Read(Temp("pdm.html")).find("<svg"), std::string::npos);
  EXPECT_EQ(Exec("compare " + pdm_id + " " + pdm_id + db + " --format markdown"), 0);
  EXPECT_NE(Out().find("no difference detected"), std::string::npos);
}

TEST_F(CompareCli, ImportRecordsAFolderOnceAndBadInputIsRefused) {
  const std::string other = " --db " + Temp("other.sqlite");
  ASSERT_EQ(Exec("import " + Temp("pdm-closed") + other), 0) << Err();
  EXPECT_NE(Out().find("recorded as run "), std::string::npos);
  ASSERT_EQ(Exec("import " + Temp("pdm-closed") + other), 0) << Err();
  EXPECT_NE(Out().find("already recorded as run "), std::string::npos);
  ASSERT_EQ(Exec("runs" + other), 0);
  EXPECT_NE(Out().find("pdm-closed"), std::string::npos);

  // Unknown ids name the closest; a damaged folder is refused naming the file.
  EXPECT_EQ(Exec("compare 0123456789ab " + Temp("pdm-closed") + other), 2);
  EXPECT_NE(Err().find("closest"), std::string::npos);
  std::ofstream(Temp("stand-still/scenes.csv"), std::ios::app) << "s0/x,s0,1\n";
  EXPECT_EQ(Exec("compare " + Temp("pdm-closed") + " " + Temp("stand-still")), 2);
  EXPECT_NE(Err().find("scenes.csv"), std::string::npos);
  EXPECT_EQ(Exec("import " + Temp("stand-still") + other), 2);
  EXPECT_EQ(Exec("compare " + Temp("pdm-closed") + " " + Temp("pdm-closed") + " --format yaml"), 2);
}

}  // namespace
}  // namespace gtrs::bench
