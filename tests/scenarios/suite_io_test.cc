#include "scenarios/suite_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/support/test_support.h"

namespace gtrs::scenarios {
namespace {

namespace fs = std::filesystem;

const std::string kSuites = std::string(GTRS_SOURCE_DIR) + "/scenarios/suites/";

void WriteFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::map<std::string, int> TagCounts(const Suite& suite) {
  std::map<std::string, int> counts;
  for (const Scenario& s : suite.scenarios) {
    for (const std::string& tag : s.tags) ++counts[tag];
  }
  return counts;
}

bool IsHex64(const std::string& s) {
  return s.size() == 64 && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

// Every scenario of a shipped suite names existing absolute files.
void ExpectResolvedFiles(const Suite& suite) {
  for (const Scenario& s : suite.scenarios) {
    std::vector<std::string> files = {s.net_file};
    files.insert(files.end(), s.route_files.begin(), s.route_files.end());
    files.insert(files.end(), s.additional_files.begin(), s.additional_files.end());
    for (const std::string& f : files) {
      EXPECT_TRUE(fs::path(f).is_absolute()) << s.name << ": " << f;
      EXPECT_TRUE(fs::is_regular_file(f)) << s.name << ": " << f;
    }
    EXPECT_GE(s.t0_s, s.ego.depart_s + kMinHistoryS) << s.name;
    EXPECT_FALSE(s.tags.empty()) << s.name;
  }
}

TEST(ShippedSuites, DefaultHasEveryScenarioKind) {
  const Suite suite = LoadSuite(kSuites + "default.json");
  EXPECT_EQ(suite.name, "default");
  EXPECT_TRUE(IsHex64(suite.hash)) << suite.hash;
  ASSERT_EQ(suite.scenarios.size(), 68u);
  ExpectResolvedFiles(suite);
  const std::map<std::string, int> expected = {
      {"signalised", 51}, {"grid", 36},        {"spider", 6},           {"straight", 26},
      {"left-turn", 19},  {"right-turn", 14},  {"unprotected-left", 6}, {"priority-junction", 8},
      {"merge", 9},       {"on-ramp", 3},      {"motorway", 5},         {"lane-drop", 4},
      {"dense-queue", 6}, {"blocked-lane", 7}, {"pedestrians", 6},      {"crossing", 6},
      {"cyclists", 5}};
  const std::map<std::string, int> counts = TagCounts(suite);
  for (const auto& [tag, n] : expected) {
    EXPECT_EQ(counts.count(tag) ? counts.at(tag) : 0, n) << tag;
  }
  EXPECT_EQ(counts.size(), expected.size()) << "a tag without an expected count";
  for (const Scenario& s : suite.scenarios) {
    EXPECT_FALSE(s.ego.route.empty()) << s.name << ": the harness inserts every ego";
    EXPECT_EQ(s.ego.vehicle_id, "ego") << s.name;
    EXPECT_EQ(s.followups, 4) << s.name;
    EXPECT_DOUBLE_EQ(s.duration_s, 15.0) << s.name;
  }
}

TEST(ShippedSuites, BolognaTakesEgosFromTheRealDemand) {
  const Suite suite = LoadSuite(kSuites + "bologna.json");
  ASSERT_EQ(suite.scenarios.size(), 25u);
  ExpectResolvedFiles(suite);
  std::set<std::string> egos, first_edges;
  double first_t0 = 1e9, last_t0 = 0.0;
  for (const Scenario& s : suite.scenarios) {
    EXPECT_TRUE(s.ego.route.empty()) << s.name;
    EXPECT_EQ(fs::path(s.net_file).filename(), "acosta_buslanes.net.xml");
    ASSERT_EQ(s.route_files.size(), 2u);
    EXPECT_EQ(fs::path(s.route_files[0]).filename(), "acosta.rou.xml");
    EXPECT_EQ(s.additional_files.size(), 3u);
    EXPECT_GT(s.ego.depart_s, 0.0) << s.name << ": depart_s comes from acosta.rou.xml";
    // Taken over inside the district, past the entry road.
    EXPECT_GE(s.t0_s - s.ego.depart_s, 8.0) << s.name;
    egos.insert(s.ego.vehicle_id);
    first_t0 = std::min(first_t0, s.t0_s);
    last_t0 = std::max(last_t0, s.t0_s);
    EXPECT_NE(std::find(s.tags.begin(), s.tags.end(), "real-world"), s.tags.end()) << s.name;
  }
  EXPECT_EQ(egos.size(), suite.scenarios.size()) << "one ego per scenario";
  EXPECT_GE(last_t0 - first_t0, 600.0) << "spread over time";
}

TEST(ShippedSuites, TrainingSharesNothingWithDefault) {
  const Suite train = LoadSuite(kSuites + "train.json");
  const Suite eval = LoadSuite(kSuites + "default.json");
  ASSERT_EQ(train.scenarios.size(), 51u);
  ExpectResolvedFiles(train);
  std::set<std::string> eval_names, eval_nets;
  for (const Scenario& s : eval.scenarios) {
    eval_names.insert(s.name);
    eval_nets.insert(s.net_file);
  }
  std::set<std::string> eval_files;
  for (const Scenario& s : eval.scenarios) {
    eval_files.insert(s.route_files.begin(), s.route_files.end());
  }
  for (const Scenario& s : train.scenarios) {
    EXPECT_FALSE(eval_names.count(s.name)) << s.name;
    EXPECT_FALSE(eval_nets.count(s.net_file)) << s.name << ": " << s.net_file;
    for (const std::string& f : s.route_files)
      EXPECT_FALSE(eval_files.count(f)) << s.name << ": " << f;
    EXPECT_EQ(s.seed, 11u) << s.name << ": default.json uses seed 1";
  }
  const std::map<std::string, int> counts = TagCounts(train);
  for (const char* tag : {"signalised", "left-turn", "right-turn", "unprotected-left", "merge",
                          "lane-drop", "dense-queue", "blocked-lane", "pedestrians", "cyclists"}) {
    EXPECT_GT(counts.count(tag) ? counts.at(tag) : 0, 0) << tag;
  }
  EXPECT_NE(train.hash, eval.hash);
}

// A tiny network and demand for the bad-input tests. The loader reads only
// edge ids and lanes, so the network need not be one SUMO can run.
class SuiteFiles : public gtrs::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    WriteFile(dir_ / "net" / "tiny.net.xml", R"(<?xml version="1.0"?>
<net version="1.9">
  <edge id=":J1_0" function="internal"><lane id=":J1_0_0" index="0" length="5.0"/></edge>
  <edge id="a" from="J0" to="J1">
    <lane id="a_0" index="0" allow="pedestrian" length="100.0"/>
    <lane id="a_1" index="1" disallow="pedestrian" length="100.0"/>
  </edge>
  <edge id="b" from="J1" to="J2"><lane id="b_0" index="0" length="80.0"/></edge>
</net>
)");
    WriteFile(dir_ / "net" / "demand.rou.xml", R"(<?xml version="1.0"?>
<routes>
  <vType id="coach" vClass="bus"/>
  <vTypeDistribution id="mix">
    <vType id="small" vClass="passenger" probability="0.5"/>
    <vType id="big" probability="0.5"/>
  </vTypeDistribution>
  <vehicle id="car1" depart="10" type="mix"><route edges="a b"/></vehicle>
  <vehicle id="bus1" depart="12" type="coach"><route edges="a b"/></vehicle>
  <vehicle id="odd" depart="triggered"><route edges="a b"/></vehicle>
  <trip id="trip1" depart="20.5" from="a" to="b"/>
  <flow id="fl" begin="0" end="100" period="10" from="a" to="b"/>
</routes>
)");
  }

  std::string WriteSuite(const std::string& scenarios, const std::string& name = "suite.json",
                         const std::string& extra = "") {
    const fs::path path = dir_ / name;
    WriteFile(path, R"({"format": "gtrs-suite/1", "name": "t", )" + extra + R"("scenarios": [)" +
                        scenarios + "]}");
    return path.string();
  }
};

constexpr char kGood[] =
    R"({"name": "ok", "tags": ["straight"], "net": "net/tiny.net.xml",
        "routes": ["net/demand.rou.xml"],
        "ego": {"route": ["a", "b"], "depart_s": 5.0, "depart_lane": 1,
                "depart_pos_m": 10.0, "depart_speed_mps": 3.0},
        "t0_s": 7.0})";

TEST_F(SuiteFiles, LoadsAndResolvesRelativePaths) {
  const std::string path = WriteSuite(kGood);
  const Suite suite = LoadSuite(path);
  ASSERT_EQ(suite.scenarios.size(), 1u);
  const Scenario& s = suite.scenarios[0];
  EXPECT_EQ(suite.file, path);
  EXPECT_EQ(s.name, "ok");
  EXPECT_EQ(s.net_file, (dir_ / "net" / "tiny.net.xml").lexically_normal().string());
  ASSERT_EQ(s.route_files.size(), 1u);
  EXPECT_EQ(s.route_files[0], (dir_ / "net" / "demand.rou.xml").lexically_normal().string());
  EXPECT_EQ(s.ego.route, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(s.ego.depart_lane, 1);
  EXPECT_DOUBLE_EQ(s.ego.depart_pos_m, 10.0);
  EXPECT_DOUBLE_EQ(s.ego.depart_speed_mps, 3.0);
  EXPECT_DOUBLE_EQ(s.t0_s, 7.0);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.followups, 4);
  EXPECT_DOUBLE_EQ(s.duration_s, 15.0);
  EXPECT_TRUE(IsHex64(suite.hash));
}

TEST_F(SuiteFiles, ResolvesAgainstTheSuiteFolderNotTheWorkingDirectory) {
  WriteFile(dir_ / "deep" / "er" / "suite.json",
            R"({"format": "gtrs-suite/1", "name": "t", "scenarios": [
                 {"name": "s", "tags": [], "net": "../../net/tiny.net.xml",
                  "routes": [")" +
                (dir_ / "net" / "demand.rou.xml").string() + R"("],
                  "ego": {"route": ["b"]}, "t0_s": 2.0}]})");
  const fs::path old = fs::current_path();
  fs::current_path(dir_ / "net");
  const Suite suite = LoadSuite("../deep/er/suite.json");
  fs::current_path(old);
  EXPECT_EQ(suite.scenarios[0].net_file,
            (dir_ / "net" / "tiny.net.xml").lexically_normal().string());
  EXPECT_EQ(suite.scenarios[0].route_files[0], (dir_ / "net" / "demand.rou.xml").string());
}

TEST_F(SuiteFiles, DefaultsAndRepeatExpand) {
  const std::string path = WriteSuite(
      R"({"name": "rep", "ego": {"route": ["a", "b"], "depart_s": 5.0},
          "t0_s": 7.0, "followups": 2, "repeat": {"count": 3, "t0_step_s": 6.5, "seed_step": 10}},
         {"name": "own", "tags": ["mine"], "seed": 9, "ego": {"route": ["b"], "depart_lane": 0},
          "t0_s": 3.0})",
      "suite.json",
      R"("defaults": {"net": "net/tiny.net.xml", "routes": ["net/demand.rou.xml"], "seed": 3,
                      "tags": ["synthetic"], "duration_s": 8.0,
                      "ego": {"vehicle_id": "me", "depart_lane": 1, "depart_speed_mps": 2.0}}, )");
  const Suite suite = LoadSuite(path);
  ASSERT_EQ(suite.scenarios.size(), 4u);
  for (int k = 0; k < 3; ++k) {
    const Scenario& s = suite.scenarios[k];
    EXPECT_EQ(s.name, "rep-0" + std::to_string(k));
    EXPECT_DOUBLE_EQ(s.ego.depart_s, 5.0 + 6.5 * k);
    EXPECT_DOUBLE_EQ(s.t0_s, 7.0 + 6.5 * k);
    EXPECT_EQ(s.seed, 3u + 10u * k);
    EXPECT_EQ(s.followups, 2);
    EXPECT_DOUBLE_EQ(s.duration_s, 8.0);
    EXPECT_EQ(s.tags, std::vector<std::string>{"synthetic"});
    EXPECT_EQ(s.ego.vehicle_id, "me");
    EXPECT_EQ(s.ego.depart_lane, 1);
    EXPECT_DOUBLE_EQ(s.ego.depart_speed_mps, 2.0);
  }
  const Scenario& own = suite.scenarios[3];
  EXPECT_EQ(own.name, "own");
  EXPECT_EQ(own.tags, std::vector<std::string>{"mine"});  // replaces the default list
  EXPECT_EQ(own.seed, 9u);
  EXPECT_EQ(own.ego.depart_lane, 0);  // ego fields merge one by one
  EXPECT_EQ(own.ego.vehicle_id, "me");
  EXPECT_DOUBLE_EQ(own.ego.depart_s, 0.0);
}

TEST_F(SuiteFiles, EgoFromTheDemandGetsItsDeparture) {
  const std::string path = WriteSuite(
      R"({"name": "car", "net": "net/tiny.net.xml", "routes": ["net/demand.rou.xml"],
          "ego": {"vehicle_id": "car1"}, "t0_s": 12.0},
         {"name": "trip", "net": "net/tiny.net.xml", "routes": ["net/demand.rou.xml"],
          "ego": {"vehicle_id": "trip1", "depart_s": 20.5}, "t0_s": 25.0})");
  const Suite suite = LoadSuite(path);
  ASSERT_EQ(suite.scenarios.size(), 2u);
  EXPECT_TRUE(suite.scenarios[0].ego.route.empty());
  EXPECT_DOUBLE_EQ(suite.scenarios[0].ego.depart_s, 10.0);
  EXPECT_DOUBLE_EQ(suite.scenarios[1].ego.depart_s, 20.5);
}

TEST_F(SuiteFiles, ReportsEveryProblemAtOnce) {
  const std::string path = WriteSuite(std::string(kGood) + "," +
                                          R"({"name": "edges", "net": "net/tiny.net.xml",
              "ego": {"route": ["a", "x", "b", "y"], "depart_lane": 0}, "t0_s": 2.0},
             {"name": "files", "net": "net/missing.net.xml", "routes": ["nope.rou.xml"],
              "ego": {"route": ["a"]}, "t0_s": 2.0},
             {"name": "times", "net": "net/tiny.net.xml",
              "ego": {"route": ["b"], "depart_s": 10.0}, "t0_s": 11.0,
              "followups": -1, "duration_s": 0},
             {"name": "ok"},
             {"name": "types", "net": 7, "seed": "one", "ego": {"route": "a"}, "t0_s": "5",
              "colour": "red"},
             {"name": "ghost", "net": "net/tiny.net.xml", "routes": ["net/demand.rou.xml"],
              "ego": {"vehicle_id": "fl.3"}, "t0_s": 50.0},
             {"name": "bus", "net": "net/tiny.net.xml", "routes": ["net/demand.rou.xml"],
              "ego": {"vehicle_id": "bus1", "depart_speed_mps": 3.0}, "t0_s": 50.0},
             {"name": "clash", "net": "net/tiny.net.xml", "routes": ["net/demand.rou.xml"],
              "ego": {"vehicle_id": "car1", "route": ["b"], "depart_pos_m": 90.0}, "t0_s": 2.0},
             )" + std::string(kGood).replace(10, 2, "has space"),
                                      "suite.json", R"("version": "two", )");
  // The format line is checked too: rewrite it wrong.
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  text.replace(text.find("gtrs-suite/1"), 12, "gtrs-suite/9");
  WriteFile(path, text);

  gtrs::testing::ExpectInputError(
      [&] { LoadSuite(path); }, path,
      {"25 problems:\n",
       "\n  format: unknown format \"gtrs-suite/9\", expected \"gtrs-suite/1\"",
       "\n  version: expected an integer, got a string",
       "\n  scenarios[1](edges).ego.route[1]: unknown edge 'x' in tiny.net.xml",
       "\n  scenarios[1](edges).ego.route[3]: unknown edge 'y' in tiny.net.xml",
       "\n  scenarios[1](edges).ego.depart_lane: lane a_0 does not allow passenger cars",
       "\n  scenarios[2](files).net: file not found: 'net/missing.net.xml'",
       "\n  scenarios[2](files).routes[0]: file not found: 'nope.rou.xml'",
       "\n  scenarios[3](times).followups: must be in [0, 1000], got -1",
       "\n  scenarios[3](times).duration_s: must be > 0, got 0",
       "\n  scenarios[3](times).t0_s: 11 is before ego depart_s 10 + 2 s of history",
       "\n  scenarios[4](ok).net: missing field",
       "\n  scenarios[4](ok).t0_s: missing field",
       "\n  scenarios[4](ok).name: scenario name 'ok' is already used by scenarios[0](ok)",
       "\n  scenarios[5](types).colour: unknown field",
       "\n  scenarios[5](types).net: expected a string, got an integer",
       "\n  scenarios[5](types).seed: expected an integer, got a string",
       "\n  scenarios[5](types).ego.route: expected an array of strings, got a string",
       "\n  scenarios[5](types).t0_s: expected a number, got a string",
       "\n  scenarios[6](ghost).ego.vehicle_id: no <vehicle> or <trip> 'fl.3'",
       "\n  scenarios[7](bus).ego.depart_speed_mps: only for an inserted ego",
       "\n  scenarios[7](bus).ego.vehicle_id: 'bus1' (type 'coach', vClass bus) is not a passenger "
       "car",
       "\n  scenarios[8](clash).ego.depart_pos_m: 90 m is beyond the end of lane b_0 (80 m)",
       "\n  scenarios[8](clash).ego.vehicle_id: 'car1' is already a vehicle in demand.rou.xml",
       "\n  scenarios[9](has space).name: 'has space': use at most 100 of"});
}

TEST_F(SuiteFiles, DemandEgoProblems) {
  const std::string path = WriteSuite(
      R"({"name": "early", "net": "net/tiny.net.xml", "routes": ["net/demand.rou.xml"],
          "ego": {"vehicle_id": "car1", "depart_s": 11.0}, "t0_s": 11.0},
         {"name": "odd", "net": "net/tiny.net.xml", "routes": ["net/demand.rou.xml"],
          "ego": {"vehicle_id": "odd"}, "t0_s": 11.0},
         {"name": "rep", "net": "net/tiny.net.xml", "routes": ["net/demand.rou.xml"],
          "ego": {"vehicle_id": "trip1"}, "t0_s": 30.0, "repeat": {"count": 2, "t0_step_s": 1}},
         {"name": "default-id", "net": "net/tiny.net.xml", "routes": ["net/demand.rou.xml"],
          "t0_s": 30.0})");
  gtrs::testing::ExpectInputError(
      [&] { LoadSuite(path); }, path,
      {"5 problems:",
       "scenarios[0](early).ego.depart_s: 11 but 'car1' departs at 10 in demand.rou.xml",
       "scenarios[0](early).t0_s: 11 is before ego depart_s 10 + 2 s",
       "scenarios[1](odd).ego.vehicle_id: 'odd' in demand.rou.xml has depart 'triggered'",
       "scenarios[2](rep).repeat: not for an ego taken from the demand",
       "scenarios[3](default-id).ego.vehicle_id: no <vehicle> or <trip> 'ego'",
       "give ego.route to insert an ego"});
}

TEST_F(SuiteFiles, ViewDegradationsPerStage) {
  EXPECT_EQ(LoadSuite(WriteSuite(kGood)).degrade_stage2, "synthetic");
  EXPECT_EQ(LoadSuite(WriteSuite(kGood)).degrade_stage1, "none");
  const Suite s = LoadSuite(
      WriteSuite(kGood, "views.json",
                 R"("views": {"degrade_stage1": "jpeg:quality=50", "degrade_stage2": "heavy"}, )"));
  EXPECT_EQ(s.degrade_stage1, "jpeg:quality=50");
  EXPECT_EQ(s.degrade_stage2, "heavy");
  const std::string bad =
      WriteSuite(kGood, "bad.json", R"("views": {"degrade_stage2": 3, "blur": "x"}, )");
  gtrs::testing::ExpectInputError(
      [&] { LoadSuite(bad); }, bad,
      {"views.degrade_stage2: expected a degradation spec string", "views.blur: unknown field"});
}

TEST_F(SuiteFiles, TopLevelProblems) {
  WriteFile(dir_ / "a.json", R"({"format": "gtrs-suite/1", "scenarios": []})");
  gtrs::testing::ExpectInputError(
      [&] { LoadSuite(Temp("a.json")); }, Temp("a.json"),
      {"2 problems:", "name: missing field", "scenarios: no scenarios"});
  WriteFile(dir_ / "b.json", R"({"format": "gtrs-suite/1", "name": "b", "scenarios": [)");
  gtrs::testing::ExpectInputError([&] { LoadSuite(Temp("b.json")); }, Temp("b.json"),
                                  {"1 problem:", "not valid JSON"});
  WriteFile(dir_ / "c.json", R"([1, 2])");
  gtrs::testing::ExpectInputError([&] { LoadSuite(Temp("c.json")); }, Temp("c.json"),
                                  {"expected a JSON object at the top, got an array"});
  gtrs::testing::ExpectInputError([&] { LoadSuite(Temp("none.json")); }, Temp("none.json"),
                                  {"cannot read the suite file"});
  WriteFile(dir_ / "d.json", R"({"format": "gtrs-suite/1", "name": "d", "scenarios": [
      {"name": "s", "net": "net/tiny.net.xml", "ego": {"route": ["a"], "depart_lane": 1},
       "t0_s": 2.05, "repeat": {"count": 2}}]})");
  gtrs::testing::ExpectInputError(
      [&] { LoadSuite(Temp("d.json")); }, Temp("d.json"),
      {"2 problems:", "scenarios[0](s).t0_s: must be a multiple of the 0.1 s step, got 2.05",
       "scenarios[0](s).repeat: every copy would be the same scenario"});
  WriteFile(dir_ / "e.json", R"({"format": "gtrs-suite/1", "name": "e", "scenarios": [
      {"name": "s", "net": "net/demand.rou.xml", "routes": ["net/tiny.net.xml"],
       "ego": {"route": ["a"]}, "t0_s": 2}]})");
  gtrs::testing::ExpectInputError(
      [&] { LoadSuite(Temp("e.json")); }, Temp("e.json"),
      {"2 problems:",
       "scenarios[0](s).net: demand.rou.xml: not a SUMO network (root element <routes>",
       "scenarios[0](s).routes[0]: tiny.net.xml: a network, not a route or additional file"});
}

TEST_F(SuiteFiles, AFileProblemIsReportedOnce) {
  const std::string path = WriteSuite(
      R"({"name": "a", "net": "gone.net.xml", "ego": {"route": ["a"]}, "t0_s": 2.0},
         {"name": "b", "net": "gone.net.xml", "ego": {"route": ["a"]}, "t0_s": 2.0},
         {"name": "c", "net": "gone.net.xml", "ego": {"route": ["a"]}, "t0_s": 2.0})");
  gtrs::testing::ExpectInputError(
      [&] { LoadSuite(path); }, path,
      {"1 problem:\n  scenarios[0](a).net: file not found: 'gone.net.xml'",
       "(also named by 2 more scenarios)"});
}

TEST_F(SuiteFiles, HashFollowsTheBytesOfEveryNamedFile) {
  const std::string path = WriteSuite(kGood);
  const std::string first = LoadSuite(path).hash;
  EXPECT_EQ(LoadSuite(path).hash, first);

  // Same bytes elsewhere: same hash (paths are not hashed).
  fs::create_directories(dir_ / "copy");
  fs::copy(dir_ / "net", dir_ / "copy" / "net", fs::copy_options::recursive);
  fs::copy_file(path, dir_ / "copy" / "suite.json");
  EXPECT_EQ(LoadSuite((dir_ / "copy" / "suite.json").string()).hash, first);

  // A changed route file changes it.
  {
    std::ofstream out(dir_ / "net" / "demand.rou.xml", std::ios::app);
    out << "<!-- edited -->\n";
  }
  const std::string after_routes = LoadSuite(path).hash;
  EXPECT_NE(after_routes, first);
  // So does a changed network, and a changed suite file.
  {
    std::ofstream out(dir_ / "net" / "tiny.net.xml", std::ios::app);
    out << " ";
  }
  const std::string after_net = LoadSuite(path).hash;
  EXPECT_NE(after_net, after_routes);
  {
    std::ofstream out(path, std::ios::app);
    out << "\n";
  }
  EXPECT_NE(LoadSuite(path).hash, after_net);
}

TEST_F(SuiteFiles, ResolvedJsonLoadsToTheSameScenarios) {
  const std::string path =
      WriteSuite(std::string(kGood) + "," +
                 R"({"name": "car", "net": "net/tiny.net.xml", "routes": ["net/demand.rou.xml"],
          "ego": {"vehicle_id": "car1"}, "t0_s": 12.0, "repeat": {"count": 1}})");
  const Suite suite = LoadSuite(path);
  WriteFile(dir_ / "elsewhere" / "resolved.json", SuiteToJson(suite));
  const Suite again = LoadSuite((dir_ / "elsewhere" / "resolved.json").string());
  ASSERT_EQ(again.scenarios.size(), suite.scenarios.size());
  for (size_t i = 0; i < suite.scenarios.size(); ++i) {
    const Scenario& a = suite.scenarios[i];
    const Scenario& b = again.scenarios[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.tags, b.tags);
    EXPECT_EQ(a.net_file, b.net_file);
    EXPECT_EQ(a.route_files, b.route_files);
    EXPECT_EQ(a.additional_files, b.additional_files);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.ego.vehicle_id, b.ego.vehicle_id);
    EXPECT_EQ(a.ego.route, b.ego.route);
    EXPECT_DOUBLE_EQ(a.ego.depart_s, b.ego.depart_s);
    EXPECT_EQ(a.ego.depart_lane, b.ego.depart_lane);
    EXPECT_DOUBLE_EQ(a.ego.depart_pos_m, b.ego.depart_pos_m);
    EXPECT_DOUBLE_EQ(a.ego.depart_speed_mps, b.ego.depart_speed_mps);
    EXPECT_DOUBLE_EQ(a.t0_s, b.t0_s);
    EXPECT_EQ(a.followups, b.followups);
    EXPECT_DOUBLE_EQ(a.duration_s, b.duration_s);
  }
}

}  // namespace
}  // namespace gtrs::scenarios
