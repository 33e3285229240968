// `gtrs-bench run` and `export-scenes` with real SUMO worlds on the small
// grid fixture: results byte-identical on repeat and for 1 and 2 jobs.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/export_command.h"
#include "bench/run_command.h"
#include "core/scene_io.h"
#include "metrics/epdms.h"
#include "sim/sumo/sumo_world.h"
#include "tests/support/test_support.h"

namespace gtrs::bench {
namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

scenarios::Suite GridSuite() {
  scenarios::Suite suite;
  suite.name = "grid-fixture";
  for (int i = 0; i < 3; ++i) {
    scenarios::Scenario s;
    s.name = "grid-" + std::to_string(i);
    s.net_file = std::string(GTRS_TEST_FIXTURES) + "/sumo/grid3.net.xml";
    s.route_files = {std::string(GTRS_TEST_FIXTURES) + "/sumo/grid3.rou.xml"};
    s.seed = 11 + i;
    s.ego.route = {"A1B1", "B1C1"};
    s.ego.depart_s = 0.0;
    s.ego.depart_pos_m = 20.0 + 10.0 * i;
    s.ego.depart_speed_mps = 5.0;
    s.t0_s = 4.0;
    s.followups = 2;
    s.duration_s = 4.0;
    suite.scenarios.push_back(s);
  }
  return suite;
}

sim::WorldFactory Sumo() {
  return [](const scenarios::Scenario& s) { return sim::OpenSumoWorld(s); };
}

class SumoRun : public testing::TempDirTest {};

TEST_F(SumoRun, TwoStageIsReproducibleForOneAndTwoJobs) {
  std::ostringstream out, progress;
  RunArgs args;
  args.progress = false;
  args.out_dir = Temp("one");
  RunSuite(args, GridSuite(), Sumo(), out, progress);
  args.out_dir = Temp("again");
  RunSuite(args, GridSuite(), Sumo(), out, progress);
  args.out_dir = Temp("two");
  args.jobs = 2;
  RunSuite(args, GridSuite(), Sumo(), out, progress);
  for (const char* f : {"scenes.csv", "summary.json"}) {
    EXPECT_EQ(Read(Temp(std::string("one/") + f)), Read(Temp(std::string("again/") + f))) << f;
    EXPECT_EQ(Read(Temp(std::string("one/") + f)), Read(Temp(std::string("two/") + f))) << f;
  }
  const auto summary = nlohmann::json::parse(Read(Temp("one/summary.json")));
  EXPECT_EQ(summary["harness_failures"].size(), 0u) << summary.dump(1);
  EXPECT_EQ(summary["scenes"], 3 * (2 + 2 * 2));
  EXPECT_GT(summary["epdms"].get<double>(), 0.0);
}

TEST_F(SumoRun, ClosedLoopAndLogReplayRun) {
  std::ostringstream out, progress;
  RunArgs args;
  args.progress = false;
  args.mode = "closed-loop";
  args.out_dir = Temp("cl");
  RunSuite(args, GridSuite(), Sumo(), out, progress);
  const auto cl = nlohmann::json::parse(Read(Temp("cl/summary.json")));
  EXPECT_EQ(cl["harness_failures"].size(), 0u) << cl.dump(1);
  EXPECT_EQ(cl["plans"], 3 * 8);
  args.mode = "two-stage";
  args.traffic = "log-replay";
  args.out_dir = Temp("replay");
  RunSuite(args, GridSuite(), Sumo(), out, progress);
  const auto lr = nlohmann::json::parse(Read(Temp("replay/summary.json")));
  EXPECT_EQ(lr["harness_failures"].size(), 0u) << lr.dump(1);
}

TEST_F(SumoRun, ExportedScenesScore) {
  std::ostringstream out, progress;
  ExportArgs args;
  args.progress = false;
  args.out_dir = Temp("scenes");
  EXPECT_EQ(RunExport(args, GridSuite(), Sumo(), out, progress), 6);
  const core::Scene scene = core::ReadScene(Temp("scenes/grid-0_a.json"));
  ASSERT_TRUE(scene.pdm_closed);
  ASSERT_TRUE(scene.human);
  EXPECT_FALSE(scene.map.lanes.empty());
  EXPECT_FALSE(scene.route.centerline.empty());
  const metrics::SceneScores s = metrics::ScoreScene(scene, {});
  ASSERT_EQ(s.candidates.size(), 1u);
  EXPECT_EQ(s.candidates[0].dac, 1.0);  // PDM-Closed stays on the road
  EXPECT_EQ(s.candidates[0].nc, 1.0);
}

}  // namespace
}  // namespace gtrs::bench
