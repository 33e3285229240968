// `gtrs-bench run` and `export-scenes` with real SUMO worlds on the small
// grid fixture: results byte-identical on repeat and for 1 and 2 jobs. And
// the closed loop on the shipped default suite: its networks fit the car,
// and PDM-Closed drives a subset of it cleanly.

#include <gtest/gtest.h>
#include <libsumo/libsumo.h>

#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "bench/collect_command.h"
#include "bench/compare_command.h"
#include "bench/compare_pictures.h"
#include "bench/export_command.h"
#include "bench/planners.h"
#include "bench/render_command.h"
#include "bench/replay.h"
#include "bench/results/compare.h"
#include "bench/run_command.h"
#include "bench/video_command.h"
#include "bench/vocab_command.h"
#include "core/png.h"
#include "core/rotated_frame.h"
#include "core/scene_io.h"
#include "metrics/epdms.h"
#include "metrics/path.h"
#include "metrics/scene_context.h"
#include "planner/constant_velocity.h"
#include "planner/gtrs/dataset.h"
#include "planner/gtrs/vocabulary.h"
#include "scenarios/suite_io.h"
#include "sim/render/camera_rig.h"
#include "sim/render/sensors.h"
#include "sim/render/video.h"
#include "sim/sumo/sumo_world.h"
#include "tests/support/test_support.h"

namespace gtrs::bench {
namespace {

using testing::Read;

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

// Worlds as gtrs-bench opens them: from the state at the handover (here
// computed for each world; bench/cache_command.h).
sim::WorldFactory Sumo() {
  return [](const scenarios::Scenario& s) {
    sim::SumoOptions o;
    o.start = sim::SumoOptions::Start::kFromState;
    return sim::OpenSumoWorld(s, o);
  };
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

// Constant velocity that breaks the running simulation through libsumo
// when it plans the scene `kToken`: the ego removed, or SUMO closed, as a
// crashed or misbehaving simulator would leave it.
template <const char* kName, const char* kToken, bool kClose>
class SumoFault : public planner::Planner {
 public:
  std::string name() const override { return kName; }
  core::Trajectory Plan(const planner::PlannerInput& in) override {
    if (in.scene.token == kToken) {
      if (kClose)
        libsumo::Simulation::close();
      else
        libsumo::Vehicle::remove("ego");
    }
    return cv_.Plan(in);
  }

 private:
  planner::ConstantVelocityPlanner cv_;
};
constexpr char kRemoveEgo[] = "remove-ego", kRemoveAt[] = "grid-1/a";
constexpr char kCloseSumo[] = "close-sumo", kCloseAt[] = "grid-1/cl3";

// The rows of scenes.csv (after its header) whose scenario is not `skip`.
std::vector<std::string> RowsWithout(const std::string& csv, const std::string& skip) {
  std::istringstream in(csv);
  std::vector<std::string> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line))
    if (line.rfind(skip + "/", 0) != 0) rows.push_back(line);
  return rows;
}

// A SUMO error in the middle of a scenario (injected: the ego removed from
// the simulation in a two-stage rollout, SUMO closed in a closed-loop
// drive) is that scenario's harness failure with SUMO's reason, never a
// score, and the other scenarios score as in a run without the fault.
TEST_F(SumoRun, ASumoErrorMidScenarioIsAHarnessFailureOfThatScenarioOnly) {
  static const bool registered = [] {
    RegisterPlanner(kRemoveEgo,
                    [] { return std::make_unique<SumoFault<kRemoveEgo, kRemoveAt, false>>(); });
    RegisterPlanner(kCloseSumo,
                    [] { return std::make_unique<SumoFault<kCloseSumo, kCloseAt, true>>(); });
    return true;
  }();
  (void)registered;
  for (const std::string mode : {"two-stage", "closed-loop"}) {
    std::ostringstream out, progress;
    RunArgs args;
    args.progress = false;
    args.jobs = 2;
    args.mode = mode;
    args.planner = "constant-velocity";
    args.out_dir = Temp(mode + "-clean");
    RunSuite(args, GridSuite(), Sumo(), out, progress);
    args.planner = mode == "two-stage" ? kRemoveEgo : kCloseSumo;
    args.out_dir = Temp(mode + "-fault");
    RunSuite(args, GridSuite(), Sumo(), out, progress);
    const auto summary = nlohmann::json::parse(Read(Temp(mode + "-fault/summary.json")));
    ASSERT_EQ(summary["harness_failures"].size(), 1u) << summary.dump(1);
    EXPECT_EQ(summary["harness_failures"][0]["scenario"], "grid-1");
    const std::string why = summary["harness_failures"][0]["error"].get<std::string>();
    EXPECT_NE(why.find(mode == "two-stage" ? "the ego 'ego' is not in the simulation"
                                           : "SUMO (grid-1, t=? s): SetEgoExternal"),
              std::string::npos)
        << why;
    const std::string scenes = Read(Temp(mode + "-fault/scenes.csv"));
    EXPECT_EQ(scenes.find("grid-1/"), std::string::npos) << mode;
    EXPECT_EQ(RowsWithout(scenes, "grid-1"),
              RowsWithout(Read(Temp(mode + "-clean/scenes.csv")), "grid-1"))
        << mode;
  }
}

// Several planners in one run fork each from the same warmed-up SUMO: the
// files are those of separate runs (libsumo's state lives in process
// memory, so the fork is an exact checkpoint).
TEST_F(SumoRun, SeveralPlannersInOneRunEqualSeparateRuns) {
  std::ostringstream out, progress;
  RunArgs args;
  args.progress = false;
  args.jobs = 2;
  args.planner = "pdm-closed,constant-velocity";
  args.out_dir = Temp("both");
  RunSuite(args, GridSuite(), Sumo(), out, progress);
  for (const std::string planner : {"pdm-closed", "constant-velocity"}) {
    RunArgs one = args;
    one.planner = planner;
    one.out_dir = Temp(planner);
    RunSuite(one, GridSuite(), Sumo(), out, progress);
    for (const char* f : {"scenes.csv", "summary.json", "manifest.json"})
      EXPECT_EQ(Read(Temp("both/" + planner + "/" + f)), Read(Temp(planner + "/" + f)))
          << planner << " " << f;
  }
}

// PDM-Closed and constant velocity on the first `limit` scenarios of the
// shipped default suite, in one run into `out`.
scenarios::Suite ShippedDefault() {
  return scenarios::LoadSuite(std::string(GTRS_SOURCE_DIR) + "/scenarios/suites/default.json");
}
RunArgs TwoPlanners(int limit, const std::string& mode, const std::string& out) {
  RunArgs args;
  args.progress = false;
  args.jobs = 2;
  args.limit = limit;
  args.mode = mode;
  args.planner = "pdm-closed,constant-velocity";
  args.out_dir = out;
  return args;
}

// A recorded run replays: the same scenes and scores (checked by the
// replay), and the pictures of compare's page come from it.
TEST_F(SumoRun, RecordedRunsReplayAndComparePagesShowTheFlippedScenes) {
  const scenarios::Suite suite = ShippedDefault();
  std::ostringstream out, progress;
  RunSuite(TwoPlanners(2, "two-stage", Temp("runs")), suite, Sumo(), out, progress);
  results::RunFolder pdm = results::ReadRunFolder(Temp("runs/pdm-closed"));
  const std::string first = suite.scenarios[0].name;
  const Replay replay = ReplayScenario(pdm, "pdm", first, Sumo());
  size_t rows = 0;
  for (const sim::SceneRow& r : pdm.scenes) rows += r.scenario == first;
  ASSERT_EQ(replay.scenes.size(), rows);
  EXPECT_EQ(replay.scenes[1].scene.token, first + "/a");
  EXPECT_EQ(replay.Scene(first + "/f0/now").plan.poses.size(), 40u);  // PDM-Closed: 4 s at 0.1 s
  // A record the replay does not reproduce is refused.
  for (sim::SceneRow& r : pdm.scenes)
    if (r.token == first + "/a") r.scores.epdms += 0.01;
  testing::ExpectInputError([&] { ReplayScenario(pdm, "pdm", first, Sumo()); }, "pdm",
                            {"does not give the recorded scores"});

  CompareArgs c;
  c.base = Temp("runs/pdm-closed");
  c.next = Temp("runs/constant-velocity");
  c.resample.resamples = 500;
  c.html_dir = Temp("page");
  c.pictures = 2;
  std::ostringstream text;
  EXPECT_EQ(RunCompare(c, text, ReplayedFlipPictures(Sumo())), 0);
  const results::Comparison cmp =
      results::CompareRuns({"b", results::ReadRunFolder(c.base)},
                           {"n", results::ReadRunFolder(c.next)}, results::CompareOptions{});
  const std::string page = Read(Temp("page/index.html"));
  size_t figures = 0;
  for (size_t at = page.find("<figure>"); at != std::string::npos;
       at = page.find("<figure>", at + 1))
    ++figures;
  EXPECT_EQ(figures, std::min<size_t>(2, cmp.flips.size()));
  if (!cmp.flips.empty())
    EXPECT_NE(page.find("alt=\"" + cmp.flips[0].token + " BEV\""), std::string::npos);
}

// A closed-loop drive as a video: one frame per plan, two runs side by side.
TEST_F(SumoRun, VideosShowClosedLoopDrivesPlanByPlan) {
  const scenarios::Suite suite = ShippedDefault();
  std::ostringstream out, progress;
  const RunArgs args = TwoPlanners(1, "closed-loop", Temp("cl"));
  RunSuite(args, suite, Sumo(), out, progress);
  const std::string scenario = suite.scenarios[0].name;
  VideoArgs v;
  v.run = Temp("cl/pdm-closed");
  v.scenario = scenario;
  EXPECT_EQ(RunVideo(v, Sumo()), Temp("cl/pdm-closed/" + scenario + ".mp4"));
  const results::RunFolder run = results::ReadRunFolder(v.run);
  const render::VideoInfo one = render::ReadVideoInfo(Temp("cl/pdm-closed/" + scenario + ".mp4"));
  EXPECT_EQ(one.frames, static_cast<int>(run.scenes.size()));  // one plan every 0.5 s
  EXPECT_DOUBLE_EQ(one.fps, 2.0);
  v.compare = Temp("cl/constant-velocity");
  v.out_path = Temp("both.mp4");
  RunVideo(v, Sumo());
  const render::VideoInfo both = render::ReadVideoInfo(Temp("both.mp4"));
  EXPECT_EQ(both.frames, one.frames);
  EXPECT_GT(both.width, 2 * one.width - 20);
  EXPECT_EQ(both.width % 2, 0);
  // Two-stage runs have no drive to show.
  RunArgs two = args;
  two.mode = "two-stage";
  two.planner = "pdm-closed";
  two.out_dir = Temp("two");
  RunSuite(two, suite, Sumo(), out, progress);
  v.run = Temp("two");
  v.compare.clear();
  testing::ExpectInputError([&] { RunVideo(v, Sumo()); }, Temp("two"), {"closed-loop drives"});
}

// navsim-v2-epdms-one-stage: the same stage-1 scenes as the two-stage run,
// no stage 2, the plain stage-1 mean as the score, the version stamped.
TEST_F(SumoRun, OneStageMetricScoresStageOneOnly) {
  std::ostringstream out, progress;
  RunArgs args;
  args.progress = false;
  args.jobs = 2;
  args.out_dir = Temp("two");
  RunSuite(args, GridSuite(), Sumo(), out, progress);
  args.metric = "navsim-v2-epdms-one-stage";
  args.out_dir = Temp("one");
  RunSuite(args, GridSuite(), Sumo(), out, progress);
  const auto two = nlohmann::json::parse(Read(Temp("two/summary.json")));
  const auto one = nlohmann::json::parse(Read(Temp("one/summary.json")));
  EXPECT_EQ(two["metric_spec"], "navsim-v2-epdms (docs/epdms.md)");
  EXPECT_EQ(one["metric_spec"], "navsim-v2-epdms-one-stage (docs/epdms.md)");
  EXPECT_EQ(nlohmann::json::parse(Read(Temp("one/manifest.json")))["metric_spec"],
            one["metric_spec"]);
  EXPECT_EQ(one["scenes"], 3 * 2);
  EXPECT_FALSE(one.contains("stage_two"));
  EXPECT_EQ(one["stage_one"], two["stage_one"]);  // the same stage-1 scenes and scores
  EXPECT_EQ(one["epdms"], two["stage_one"]["epdms"]);
  EXPECT_NE(out.str().find("stage 1 only"), std::string::npos);
  // Three versions side by side from the same rollouts: each equals its own run.
  args.metric = "navsim-v2-epdms,navsim-v2-epdms-pre151,navsim-v2-epdms-one-stage";
  args.out_dir = Temp("all");
  std::ostringstream table;
  RunSuite(args, GridSuite(), Sumo(), table, progress);
  const auto all = nlohmann::json::parse(Read(Temp("all/summary.json")));
  ASSERT_EQ(all["versions"].size(), 3u);
  EXPECT_EQ(all["epdms"], two["epdms"]);
  EXPECT_EQ(all["scenes"], two["scenes"]);
  EXPECT_EQ(all["versions"][0]["combined"], two["combined"]);
  EXPECT_EQ(all["versions"][2]["metric"], "navsim-v2-epdms-one-stage");
  EXPECT_EQ(all["versions"][2]["epdms"], one["epdms"]);
  EXPECT_TRUE(all["versions"][1].contains("stage_two"));
  const std::string csv = Read(Temp("all/scenes.csv"));
  const auto count = [&](const std::string& what) {
    size_t n = 0;
    for (size_t at = csv.find(what); at != std::string::npos; at = csv.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count(",navsim-v2-epdms,"), 3u * (2 + 2 * 2));
  EXPECT_EQ(count(",navsim-v2-epdms-pre151,"), 3u * (2 + 2 * 2));
  EXPECT_EQ(count(",navsim-v2-epdms-one-stage,"), 3u * 2);
  for (const char* name : {"navsim-v2-epdms\n", "navsim-v2-epdms-pre151\n", "stage 1 only"})
    EXPECT_NE(table.str().find(name), std::string::npos) << name;
  // Versions that do not apply are refused before any work.
  // NAVSIM v1.1's PDMS of the same stage-1 scenes, in its own columns.
  args.metric = "navsim-v1-pdms";
  args.out_dir = Temp("v1");
  std::ostringstream v1_table;
  RunSuite(args, GridSuite(), Sumo(), v1_table, progress);
  const auto v1 = nlohmann::json::parse(Read(Temp("v1/summary.json")));
  EXPECT_EQ(v1["scenes"], 3 * 2);
  EXPECT_TRUE(v1["stage_one"].contains("pdms"));
  EXPECT_TRUE(v1["stage_one"].contains("c"));
  EXPECT_FALSE(v1["stage_one"].contains("tlc"));
  EXPECT_EQ(v1["epdms"], v1["stage_one"]["pdms"]);
  EXPECT_NE(v1_table.str().find("PDMS"), std::string::npos);
  EXPECT_NE(Read(Temp("v1/scenes.csv")).find(",navsim-v1-pdms,"), std::string::npos);
  args.metric = "navsim-v2-epdms-pre151";
  args.mode = "closed-loop";
  testing::ExpectInputError([&] { RunSuite(args, GridSuite(), Sumo(), out, progress); }, "--metric",
                            {"does not apply to closed loop"});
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

scenarios::Suite DefaultSuite(const std::set<std::string>& names) {
  scenarios::Suite suite =
      scenarios::LoadSuite(std::string(GTRS_SOURCE_DIR) + "/scenarios/suites/default.json");
  std::vector<scenarios::Scenario> kept;
  for (const scenarios::Scenario& s : suite.scenarios)
    if (names.count(s.name)) kept.push_back(s);
  suite.scenarios = kept;
  return suite;
}

// The Pacifica with its rear axle on every connector centerline of the
// default suite's networks (heading along it) stays inside the drivable
// area (DAC's test, to 10 cm). SUMO's default junctions (4-m kerbs, internal lanes of 5 points, a
// 16-m lane-drop connector) put its front corner outside the lanes in left
// turns and the lane drop: the first harness cause of issue 19.
TEST(ShippedNetworks, TheCarFitsEveryConnector) {
  const scenarios::Suite suite =
      DefaultSuite({"sig-left-east-north-01", "spider-left-01", "unprotected-left-major-01",
                    "lane-drop-right-01", "merge-on-ramp-01", "pedestrians-left-01"});
  ASSERT_EQ(suite.scenarios.size(), 6u);
  const core::VehicleParams car;
  int checked = 0;
  for (const scenarios::Scenario& sc : suite.scenarios) {
    const std::unique_ptr<sim::World> world = sim::OpenSumoWorld(sc);
    const core::Map map = world->MapNear({0.0, 0.0}, 1e5);
    // DAC's test: every corner of the box on some drivable polygon.
    std::vector<const core::Polygon*> drivable;
    for (const core::Lane& l : map.lanes) drivable.push_back(&l.polygon);
    for (const core::Roadblock& r : map.roadblocks) drivable.push_back(&r.polygon);
    for (const auto& i : map.intersections) drivable.push_back(&i.polygon);
    const auto on_road = [&](core::Vec2 c) {
      for (const core::Polygon* p : drivable)
        if (core::DistanceToPolygon(*p, c) == 0.0) return true;
      return false;
    };
    for (const core::Lane& lane : map.lanes) {
      if (!lane.connector || lane.centerline.size() < 2) continue;
      const metrics::Path path = metrics::Path::FromPoints(lane.centerline);
      for (double s = 0.0; s <= path.length(); s += 0.5) {
        const core::Pose2 p = path.Interpolate(s);
        const core::Quad box = metrics::EgoBox(car, p.x, p.y, p.heading);
        double worst = 0.0;  // how far the farthest corner lies off the road
        for (const core::Vec2& c : box) {
          if (on_road(c)) continue;
          double off = std::numeric_limits<double>::infinity();
          for (const core::Polygon* poly : drivable)
            off = std::min(off, core::DistanceToPolygon(*poly, c));
          worst = std::max(worst, off);
        }
        // 8.5 cm at most remain, at the exits of left turns onto one-lane
        // roads; SUMO's default junctions left up to 1.14 m.
        EXPECT_LE(worst, 0.1) << sc.net_file << ": " << lane.id << " at " << s << " m";
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

// PDM-Closed in closed loop on the kinds of scene that went wrong (issue
// 19): a signalised left turn, a lane drop, a dense queue, an unprotected
// left, a right turn whose light turns yellow on the approach, and a lane
// blocked by a parked car.
TEST_F(SumoRun, PdmClosedDrivesTheClosedLoopSubsetCleanly) {
  const scenarios::Suite suite = DefaultSuite({"sig-left-east-north-01", "lane-drop-right-01",
                                               "dense-queue-east-01", "unprotected-left-major-01",
                                               "sig-right-south-west-02", "blocked-lane-east-02"});
  ASSERT_EQ(suite.scenarios.size(), 6u);
  std::ostringstream out, progress;
  RunArgs args;
  args.progress = false;
  args.mode = "closed-loop";
  args.jobs = 2;
  args.out_dir = Temp("cl");
  RunSuite(args, suite, Sumo(), out, progress);
  const auto summary = nlohmann::json::parse(Read(Temp("cl/summary.json")));
  ASSERT_EQ(summary["harness_failures"].size(), 0u) << summary.dump(1);
  ASSERT_EQ(summary["driven_per_scenario"].size(), 6u);
  for (const auto& d : summary["driven_per_scenario"]) {
    const std::string name = d["scenario"];
    EXPECT_EQ(d["at_fault_collision_windows"], 0) << name;
    EXPECT_EQ(d["red_light_windows"], 0) << name;
    EXPECT_LE(d["off_road_s"].get<double>(), 0.0) << name;
    // Yielding at the unprotected left (0.89) pulls away slower than SUMO's driver.
    EXPECT_GE(d["route_completion"].get<double>(), 0.85) << name;
  }
  EXPECT_GE(summary["driven"]["cls"]["score"].get<double>(), 0.8) << summary["driven"].dump(1);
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
  const core::Image a = core::ReadPng(args.out_path);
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
  EXPECT_EQ(core::ReadPng(args.out_path).width, a.width);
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
  scenarios::Suite suite =
      scenarios::LoadSuite(std::string(GTRS_SOURCE_DIR) + "/scenarios/suites/default.json");
  std::vector<scenarios::Scenario> keep;
  for (const auto& s : suite.scenarios)
    if (s.name == "pedestrians-right-01") keep.push_back(s);
  suite.scenarios = keep;
  ASSERT_EQ(RunExport(args, suite, Sumo(), out, progress), 2);
  const core::Scene scene = core::ReadScene(Temp("scenes/pedestrians-right-01_a.json"));
  EXPECT_FALSE(scene.map.crosswalks.empty());
}

TEST_F(SumoRun, VocabularyFromDrivesIsReproducible) {
  std::ostringstream out, progress;
  VocabArgs args;
  args.progress = false;
  args.k = 48;
  args.seed = 3;
  args.iterations = 10;
  args.out_path = Temp("v1.npy");
  const size_t n = RunVocab(args, GridSuite(), Sumo(), out, progress);
  EXPECT_GT(n, 48u);
  const planner::Vocabulary v = planner::ReadVocabulary(args.out_path);
  ASSERT_EQ(v.size(), 48u);
  // Drives go forward: most centres end well ahead of the start.
  int ahead = 0;
  for (size_t i = 0; i < v.size(); ++i) ahead += v.poses[(i * 40 + 39) * 3] > 5.0;
  EXPECT_GT(ahead, 24);
  args.out_path = Temp("v2.npy");
  args.threads = 1;
  RunVocab(args, GridSuite(), Sumo(), out, progress);
  EXPECT_EQ(Read(Temp("v1.npy")), Read(Temp("v2.npy")));
  const auto info = nlohmann::json::parse(Read(Temp("v1.npy.json")));
  EXPECT_EQ(info["trajectories"], n);
  args.k = static_cast<int>(n) + 1;
  testing::ExpectInputError([&] { RunVocab(args, GridSuite(), Sumo(), out, progress); }, "--k",
                            {"fewer than"});
}

class SumoCollect : public testing::TempDirTest {
 protected:
  // The first 300 trajectories of the GTRS authors' vocabulary.
  std::string SmallVocab() {
    planner::Vocabulary v =
        planner::ReadVocabulary(std::string(GTRS_SOURCE_DIR) + "/data/vocab/gtrs_8192.npy");
    v.poses.resize(300 * 40 * 3);
    planner::WriteVocabulary(Temp("small.npy"), v);
    return Temp("small.npy");
  }
  CollectArgs Args(const std::string& out_dir) {
    CollectArgs a;
    a.vocab_path = SmallVocab();
    a.out_dir = out_dir;
    a.frame_interval_s = 2.0;
    a.rotations = "15";
    a.views.view_size = "128x32";
    a.progress = false;
    return a;
  }
  scenarios::Suite Suite() {
    scenarios::Suite s = GridSuite();
    s.scenarios.resize(2);
    return s;
  }
};

TEST_F(SumoCollect, LabelsAreTheScoresOfTheMetricsEngine) {
  std::ostringstream out, progress;
  CollectArgs args = Args(Temp("ds"));
  args.scenes = true;
  const CollectStats st = RunCollect(args, Suite(), Sumo(), out, progress);
  EXPECT_EQ(st.frames, 2u * 3u);  // t0, t0 + 2, t0 + 4 for each scenario
  const planner::Vocabulary v = planner::ReadVocabulary(args.vocab_path);
  const planner::DatasetReader r =
      planner::DatasetReader::Open(Temp("ds"), {planner::VocabularyHash(v), "", true});
  ASSERT_EQ(r.size(), 6u);
  const planner::DatasetFrame f = r.Get(1);
  ASSERT_EQ(f.views.size(), 2u);
  EXPECT_EQ(f.future.size(), 8u);
  EXPECT_EQ(f.Front(0).width, 128);
  EXPECT_EQ(f.Bev(1).width, 128);
  // The stored scene, scored as `gtrs-bench score` does, gives the labels.
  core::Scene scene = core::ReadScene(Temp("ds/scenes/grid-0_d1.json"));
  ASSERT_EQ(scene.candidates.size(), 300);
  const metrics::SceneScores s = metrics::ScoreScene(scene, {});
  int passed_all = 0;
  for (int c = 0; c < 300; ++c) {
    const metrics::MetricScores& m = s.candidates[c];
    const double expect[8] = {m.nc, m.dac, m.ddc, m.tlc, m.ep, m.ttc, m.lk, m.hc};
    for (int k = 0; k < 8; ++k)
      ASSERT_NEAR(f.Label(0, c, k), expect[k], 1e-3) << "candidate " << c << " metric " << k;
    passed_all += m.nc * m.dac * m.ddc * m.tlc * m.ttc * m.lk == 1.0;
  }
  EXPECT_GT(passed_all, 0);
  EXPECT_LT(passed_all, 300);  // the labels tell trajectories apart
  // The rotated view's labels: the vocabulary read in the rotated frame.
  scene.candidates.poses = core::FromRotatedFrame({0.1, scene.candidates.poses}, 15.0).poses;
  const metrics::SceneScores rot = metrics::ScoreScene(scene, {});
  int differs = 0;
  for (int c = 0; c < 300; ++c) {
    ASSERT_NEAR(f.Label(1, c, 1), rot.candidates[c].dac, 1e-3);
    ASSERT_NEAR(f.Label(1, c, 4), rot.candidates[c].ep, 1e-3);
    differs += f.Label(1, c, 1) != f.Label(0, c, 1) || f.Label(1, c, 4) != f.Label(0, c, 4);
  }
  EXPECT_GT(differs, 0);
}

TEST_F(SumoCollect, LabelsOfAnotherMetricVersionAreItsSubScores) {
  std::ostringstream out, progress;
  CollectArgs args = Args(Temp("v1"));
  args.rotations.clear();
  args.scenes = true;
  args.metric = "navsim-v1-pdms";
  scenarios::Suite one = Suite();
  one.scenarios.resize(1);
  RunCollect(args, one, Sumo(), out, progress);
  const planner::DatasetManifest m = planner::ReadDatasetManifest(Temp("v1"));
  EXPECT_EQ(m.metric, "navsim-v1-pdms");
  const planner::Vocabulary v = planner::ReadVocabulary(args.vocab_path);
  const planner::DatasetReader r =
      planner::DatasetReader::Open(Temp("v1"), {planner::VocabularyHash(v), "", true});
  const planner::DatasetFrame f = r.Get(1);
  core::Scene scene = core::ReadScene(Temp("v1/scenes/grid-0_d1.json"));
  metrics::ScoreOptions o;
  o.version = metrics::MetricVersion::kPdmsV1;
  o.human_filter = false;
  const metrics::SceneScores s = metrics::ScoreScene(scene, o);
  const metrics::SceneScores v2 = metrics::ScoreScene(scene, {});
  int comfort_differs = 0;
  for (int c = 0; c < 300; ++c) {
    const metrics::MetricScores& x = s.candidates[c];
    const double expect[8] = {x.nc, x.dac, x.ddc, x.tlc, x.ep, x.ttc, x.lk, x.hc};
    for (int k = 0; k < 8; ++k) ASSERT_NEAR(f.Label(0, c, k), expect[k], 1e-3) << c << " " << k;
    comfort_differs += x.hc != v2.candidates[c].hc;
  }
  EXPECT_GT(comfort_differs, 0);  // v1's comfort of the tracked states, not EPDMS's HC
  // Into the same folder with another version: refused; a version that
  // labels as EPDMS does: refused, saying so.
  args.metric = "navsim-v2-epdms";
  testing::ExpectInputError([&] { RunCollect(args, one, Sumo(), out, progress); },
                            Temp("v1/dataset.json"), {"another suite, vocabulary or options"});
  args.metric = "navsim-v2-epdms-pre151";
  testing::ExpectInputError([&] { RunCollect(args, one, Sumo(), out, progress); }, "--metric",
                            {"labels as navsim-v2-epdms does"});
}

// Follow-up frames: the ego off the expert's path as stage 2 puts it,
// views as stage 2 renders them, labels equal to scoring the stored scene,
// reproducible, and recorded as synthetic.
TEST_F(SumoCollect, FollowUpFramesAreLabelledAsStageTwoScoresThem) {
  std::ostringstream out, progress;
  CollectArgs args = Args(Temp("fu"));
  args.rotations.clear();
  args.scenes = true;
  args.followups = 2;
  scenarios::Suite one = Suite();
  one.scenarios.resize(1);
  const CollectStats st = RunCollect(args, one, Sumo(), out, progress);
  ASSERT_EQ(st.frames, 3u * 3u) << out.str();  // each of 3 expert frames and its 2 follow-ups
  EXPECT_EQ(planner::ReadDatasetManifest(Temp("fu")).followups, 2);
  const planner::DatasetReader r = planner::DatasetReader::Open(Temp("fu"));
  ASSERT_EQ(r.size(), 9u);
  const planner::DatasetFrame expert = r.Get(3), f0 = r.Get(4), f1 = r.Get(5);
  EXPECT_EQ(expert.token, "grid-0/d1");
  EXPECT_FALSE(expert.synthetic);
  EXPECT_EQ(f0.token, "grid-0/d1/f0");
  EXPECT_TRUE(f0.synthetic);
  EXPECT_TRUE(f1.synthetic);
  EXPECT_NEAR(f0.time_s, expert.time_s + 0.1, 1e-9);
  // Perturbed starts: another speed and another future than the expert's.
  EXPECT_NE(f0.vx, expert.vx);
  EXPECT_NE(f0.vx, f1.vx);
  ASSERT_EQ(f0.future.size(), 8u);
  EXPECT_NE(f0.future[7].y, expert.future[7].y);
  // The stored scene: synthetic, no history; scored as `gtrs-bench score`
  // does (no human filter for synthetic scenes), it gives the labels.
  const core::Scene scene = core::ReadScene(Temp("fu/scenes/grid-0_d1_f0.json"));
  EXPECT_EQ(scene.kind, core::SceneKind::kSynthetic);
  EXPECT_TRUE(scene.history.empty());
  const metrics::SceneScores s = metrics::ScoreScene(scene, {});
  for (int c = 0; c < 300; ++c) {
    const metrics::MetricScores& m = s.candidates[c];
    const double expect[8] = {m.nc, m.dac, m.ddc, m.tlc, m.ep, m.ttc, m.lk, m.hc};
    for (int k = 0; k < 8; ++k)
      ASSERT_NEAR(f0.Label(0, c, k), expect[k], 1e-3) << "candidate " << c << " metric " << k;
  }
  // Its views: stage 2's (the suite's synthetic degradation), not the clean ones.
  render::SensorRig rig(SensorOptionsFor(args.views, one));
  const core::Image stage_two = rig.Render(scene, true).front;
  EXPECT_EQ(core::EncodePng(stage_two), f0.views[0].front_png);
  EXPECT_NE(core::EncodePng(rig.Render(scene, false).front), f0.views[0].front_png);
  // Again into another folder: the same bytes.
  CollectArgs again = args;
  again.out_dir = Temp("fu2");
  again.scenes = false;
  RunCollect(again, one, Sumo(), out, progress);
  EXPECT_EQ(Read(Temp("fu/shards/grid-0.gds")), Read(Temp("fu2/shards/grid-0.gds")));
  // Another follow-up count into the folder: refused.
  args.followups = 1;
  testing::ExpectInputError([&] { RunCollect(args, one, Sumo(), out, progress); },
                            Temp("fu/dataset.json"), {"another suite, vocabulary or options"});
  args.followups = -1;
  testing::ExpectInputError([&] { RunCollect(args, one, Sumo(), out, progress); }, "--followups",
                            {"[0, 16]"});
}

TEST_F(SumoCollect, ResumedCollectionEqualsAnUninterruptedOne) {
  std::ostringstream out, progress;
  RunCollect(Args(Temp("whole")), Suite(), Sumo(), out, progress);
  // An interrupted run: the first scenario done, the second's shard cut
  // short and a temporary file left behind.
  CollectArgs part = Args(Temp("part"));
  part.limit = 1;
  RunCollect(part, Suite(), Sumo(), out, progress);
  std::filesystem::copy_file(Temp("whole/shards/grid-1.gds"), Temp("part/shards/grid-1.gds"));
  std::filesystem::resize_file(Temp("part/shards/grid-1.gds"), 1000);
  { std::ofstream(Temp("part/shards/grid-1.gds.tmp")) << "partial"; }
  const CollectStats st = RunCollect(Args(Temp("part")), Suite(), Sumo(), out, progress);
  EXPECT_EQ(st.scenarios_resumed, 1u);
  EXPECT_EQ(st.scenarios_collected, 1u);
  for (const char* f : {"dataset.json", "shards/grid-0.gds", "shards/grid-1.gds"})
    EXPECT_EQ(Read(Temp(std::string("whole/") + f)), Read(Temp(std::string("part/") + f))) << f;
  // Another vocabulary or other options into the same folder: refused.
  CollectArgs other = Args(Temp("part"));
  other.rotations = "20";
  testing::ExpectInputError([&] { RunCollect(other, Suite(), Sumo(), out, progress); },
                            Temp("part/dataset.json"), {"another suite, vocabulary or options"});
}

// collect --shard I/N: the shards joined by merge are the unsharded
// collection, dataset.json and every shard file byte for byte.
TEST_F(SumoCollect, ShardedCollectionMergesIntoTheWholeOne) {
  std::ostringstream out, progress;
  scenarios::Suite suite = GridSuite();
  suite.scenarios.resize(3);
  RunCollect(Args(Temp("whole")), suite, Sumo(), out, progress);
  std::vector<std::string> parts;
  size_t nonempty = 0;
  for (int i = 0; i < 2; ++i) {
    CollectArgs a = Args(Temp("part" + std::to_string(i)));
    a.shard = std::to_string(i) + "/2";
    nonempty += RunCollect(a, suite, Sumo(), out, progress).scenarios_collected > 0;
    parts.push_back(Temp("part" + std::to_string(i)));
  }
  EXPECT_EQ(nonempty, 2u);  // both shards hold scenarios, so the merge joins something
  MergeDatasetShards(parts, Temp("merged"), out);
  EXPECT_EQ(Read(Temp("whole/dataset.json")), Read(Temp("merged/dataset.json")));
  for (const scenarios::Scenario& s : suite.scenarios) {
    const std::string f = "/shards/" + s.name + ".gds";
    EXPECT_EQ(Read(Temp("whole") + f), Read(Temp("merged") + f)) << f;
  }
  // Refused: a shard missing, given twice, one of another collection, a
  // folder that is no shard, a damaged shard file, a target holding a dataset.
  testing::ExpectInputError([&] { MergeDatasetShards({parts[0]}, Temp("m1"), out); }, "merge",
                            {"shard 1 of 2 is missing"});
  testing::ExpectInputError(
      [&] {
        MergeDatasetShards({parts[0], parts[0]}, Temp("m2"), out);
      },
      parts[0], {"is shard 0 of 2, as"});
  CollectArgs other = Args(Temp("other"));
  other.shard = "1/2";
  other.rotations = "20";
  RunCollect(other, suite, Sumo(), out, progress);
  testing::ExpectInputError(
      [&] {
        MergeDatasetShards({parts[0], Temp("other")}, Temp("m3"), out);
      },
      Temp("other"), {"another collection"});
  testing::ExpectInputError([&] { MergeDatasetShards({Temp("whole")}, Temp("m4"), out); },
                            Temp("whole/dataset.json"), {"is not a dataset shard"});
  const planner::DatasetManifest m = planner::ReadDatasetManifest(parts[1]);
  ASSERT_FALSE(m.shards.empty());
  std::filesystem::resize_file(parts[1] + "/" + m.shards[0].file, 100);
  testing::ExpectInputError([&] { MergeDatasetShards(parts, Temp("m5"), out); },
                            parts[1] + "/" + m.shards[0].file, {"does not match its manifest"});
  testing::ExpectInputError([&] { MergeDatasetShards(parts, Temp("merged"), out); }, Temp("merged"),
                            {"holds a dataset already"});
}

}  // namespace
}  // namespace gtrs::bench
