// `gtrs-bench run` and `export-scenes` with real SUMO worlds on the small
// grid fixture: results byte-identical on repeat and for 1 and 2 jobs.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/export_command.h"
#include "bench/render_command.h"
#include "bench/run_command.h"
#include "core/scene_io.h"
#include "metrics/epdms.h"
#include "scenarios/suite_io.h"
#include "sim/render/image_io.h"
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

TEST_F(SumoRun, RenderWritesTheViewsOfStageOneAndStageTwoScenes) {
  std::ostringstream out;
  RenderArgs args;
  args.suite_path = std::string(GTRS_SOURCE_DIR) + "/scenarios/suites/default.json";
  args.token = "pedestrians-right-01/a";
  args.out_path = Temp("a.png");
  RunRender(args, Sumo(), out);
  const core::Image a = render::ReadPng(args.out_path);
  // Front over back (128 + 4 + 128 high, 512 wide) and the BEV beside them.
  EXPECT_EQ(a.height, 4 + 128 + 4 + 128 + 4);
  EXPECT_EQ(a.width, 4 + 512 + 4 + 260 + 4);
  args.out_path = Temp("a2.png");
  RunRender(args, Sumo(), out);
  EXPECT_EQ(Read(Temp("a.png")), Read(Temp("a2.png")));  // same snapshot, same pixels
  args.views.rotation_deg = 15.0;
  args.out_path = Temp("a_rot.png");
  RunRender(args, Sumo(), out);
  EXPECT_NE(Read(Temp("a.png")), Read(Temp("a_rot.png")));
  args.views.rotation_deg = 0.0;
  args.token = "pedestrians-right-01/f2/prev";
  args.out_path = Temp("f2.png");
  RunRender(args, Sumo(), out);
  EXPECT_EQ(render::ReadPng(args.out_path).width, a.width);
  args.token = "pedestrians-right-01/f9/now";
  testing::ExpectInputError([&] { RunRender(args, Sumo(), out); }, "--scene", {"f0 ... f3"});
  args.token = "no-such-scenario/a";
  testing::ExpectInputError([&] { RunRender(args, Sumo(), out); }, "--scene", {"no scenario"});
}

TEST_F(SumoRun, CrossingsReachTheSceneMap) {
  std::ostringstream out, progress;
  ExportArgs args;
  args.progress = false;
  args.out_dir = Temp("scenes");
  scenarios::Suite suite = scenarios::LoadSuite(std::string(GTRS_SOURCE_DIR) + "/scenarios/suites/default.json");
  std::vector<scenarios::Scenario> keep;
  for (const auto& s : suite.scenarios)
    if (s.name == "pedestrians-right-01") keep.push_back(s);
  suite.scenarios = keep;
  ASSERT_EQ(RunExport(args, suite, Sumo(), out, progress), 2);
  const core::Scene scene = core::ReadScene(Temp("scenes/pedestrians-right-01_a.json"));
  EXPECT_FALSE(scene.map.crosswalks.empty());
}

}  // namespace
}  // namespace gtrs::bench
