// `gtrs-bench score` from the user's side: the real binary, real files.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "bench/score_command.h"
#include "core/scene_io.h"
#include "metrics/epdms.h"
#include "metrics/metric_version.h"
#include "tests/support/scene_builder.h"
#include "tests/support/test_support.h"

namespace gtrs {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status = -1;
  std::string out, err;
};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class ScoreCli : public testing::TempDirTest {
 protected:
  std::string Path(const std::string& name) const { return Temp(name); }

  CliRun Exec(const std::string& args) const {
    const std::string out = Path("stdout.txt"), err = Path("stderr.txt");
    const std::string cmd = std::string(GTRS_BENCH_BINARY) + " " + args + " >" + out + " 2>" + err;
    CliRun r;
    const int raw = std::system(cmd.c_str());
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = ReadAll(out);
    r.err = ReadAll(err);
    return r;
  }

  // A small scene with a stopped car ahead: candidates that brake, cruise, swerve.
  std::string WriteScene(const std::string& name, double ego_x = 0.0, int n = 3) {
    testing::SceneBuilder b(10.0);
    b.scene.ego.pose.x = ego_x;
    b.AddObject("stopped", core::ObjectType::kVehicle, 45.0, 0.0, 0.0, 0.0);
    std::vector<core::Trajectory> c = {testing::StraightTrajectory(10.0, -2.5),
                                       testing::StraightTrajectory(10.0),
                                       testing::LaneChangeTrajectory(10.0, -6.0, 2.0)};
    c.resize(n, testing::StraightTrajectory(8.0));
    b.Candidates(c);
    core::WriteScene(b.scene, Path(name));
    return Path(name);
  }
};

// The JSON as nlohmann's DOM prints it: what ScoresToJson must give.
nlohmann::ordered_json DomOf(const metrics::SceneScores& s, metrics::MetricVersion version) {
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(version);
  nlohmann::ordered_json j;
  j["token"] = s.token;
  j["metric"] = info.name;
  j["human_filter"] = s.human_filter;
  j["candidates"] = nlohmann::ordered_json::array();
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    nlohmann::ordered_json c;
    c["index"] = i;
    for (int k = 0; k < info.num_columns; ++k) {
      const metrics::VersionColumn& col = info.columns[static_cast<size_t>(k)];
      const std::optional<double> v = metrics::Get(s.candidates[i], col.slot);
      if (!v)
        c[col.key] = nullptr;
      else if (*v == static_cast<double>(static_cast<int64_t>(*v)))
        c[col.key] = static_cast<int64_t>(*v);
      else
        c[col.key] = *v;
    }
    j["candidates"].push_back(c);
  }
  return j;
}

TEST(ScoresToJson, PrintsWhatTheJsonLibraryPrints) {
  metrics::SceneScores s;
  s.token = "log \"a\"\\b/\u00e9\t1";  // quotes, backslash, non-ASCII, control
  s.human_filter = true;
  for (int i = 0; i < 5; ++i) {
    metrics::MetricScores m;
    m.nc = i == 1 ? 0.5 : 1.0;
    m.dac = i == 2 ? 0.0 : 1.0;
    m.ep = i == 3 ? 0.1 + 0.2 : 1.0 / (i + 3.0);
    m.ttc = 1e-310;  // subnormal
    m.hc = -0.0;
    if (i == 4) m.ec = 0.25;
    m.epdms = 0.123456789012345678 * i;
    s.candidates.push_back(m);
  }
  EXPECT_EQ(bench::ScoresToJson(s), DomOf(s, metrics::MetricVersion::kEpdms).dump(1) + "\n");

  metrics::SceneScores none = s;
  none.candidates.clear();
  none.human_filter = false;
  EXPECT_EQ(bench::ScoresToJson(none), DomOf(none, metrics::MetricVersion::kEpdms).dump(1) + "\n");

  const std::vector<metrics::MetricVersion> versions = {metrics::MetricVersion::kEpdms,
                                                        metrics::MetricVersion::kPdmsV1};
  nlohmann::ordered_json both;
  both["token"] = s.token;
  both["versions"] = {DomOf(s, versions[0]), DomOf(none, versions[1])};
  EXPECT_EQ(bench::ScoresToJson({s, none}, versions), both.dump(1) + "\n");
}

TEST_F(ScoreCli, ScoresAndPrintsJson) {
  const std::string scene = WriteScene("scene.json");
  const CliRun r = Exec("score " + scene);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["token"], "test-scene");
  EXPECT_EQ(j["human_filter"], true);
  ASSERT_EQ(j["candidates"].size(), 3u);
  const auto& c0 = j["candidates"][0];
  for (const char* key :
       {"index", "nc", "dac", "ddc", "tlc", "ep", "ttc", "lk", "hc", "ec", "epdms"})
    EXPECT_TRUE(c0.contains(key)) << key;
  EXPECT_TRUE(c0["ec"].is_null());
  EXPECT_EQ(j["candidates"][2]["dac"], 0);  // swerved off the road
  // Same numbers as the library.
  const metrics::SceneScores lib = metrics::ScoreScene(core::ReadScene(scene), {});
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(j["candidates"][i]["epdms"].template get<double>(), lib.candidates[i].epdms);
}

TEST_F(ScoreCli, CsvHasTheSameColumns) {
  const std::string scene = WriteScene("scene.json");
  const CliRun r = Exec("score " + scene + " --format csv");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.out);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header, "index,nc,dac,ddc,tlc,ep,ttc,lk,hc,ec,epdms");
  int rows = 0;
  for (std::string line; std::getline(lines, line);) ++rows;
  EXPECT_EQ(rows, 3);
}

TEST_F(ScoreCli, PrevGivesEcAndThreadsDoNotChangeResults) {
  const std::string scene = WriteScene("scene.json");
  const std::string prev = WriteScene("prev.json", -5.0);
  const CliRun one =
      Exec("score " + scene + " --prev " + prev + " --threads 1 --out " + Path("one.json"));
  const CliRun two =
      Exec("score " + scene + " --prev " + prev + " --threads 2 --out " + Path("two.json"));
  ASSERT_EQ(one.status, 0) << one.err;
  ASSERT_EQ(two.status, 0) << two.err;
  EXPECT_TRUE(one.out.empty());
  const std::string a = ReadAll(Path("one.json"));
  EXPECT_EQ(a, ReadAll(Path("two.json")));
  const auto j = nlohmann::json::parse(a);
  EXPECT_FALSE(j["candidates"][0]["ec"].is_null());
}

TEST_F(ScoreCli, MetricVersionsSideBySideWithTheirOwnColumns) {
  const std::string scene = WriteScene("scene.json");
  const CliRun one = Exec("score " + scene + " --metric navsim-v1-pdms --format csv");
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_EQ(one.out.substr(0, one.out.find('\n')), "index,nc,dac,ep,ttc,c,ddc,pdms");
  const CliRun both = Exec("score " + scene + " --metric navsim-v2-epdms,navsim-v1-pdms");
  ASSERT_EQ(both.status, 0) << both.err;
  const auto j = nlohmann::json::parse(both.out);
  ASSERT_EQ(j["versions"].size(), 2u);
  EXPECT_EQ(j["versions"][0]["metric"], "navsim-v2-epdms");
  EXPECT_EQ(j["versions"][1]["metric"], "navsim-v1-pdms");
  EXPECT_TRUE(j["versions"][0]["candidates"][0].contains("epdms"));
  EXPECT_TRUE(j["versions"][1]["candidates"][0].contains("pdms"));
  EXPECT_FALSE(j["versions"][1]["candidates"][0].contains("tlc"));
  // The same numbers as each version alone, and as the library.
  metrics::ScoreOptions v1;
  v1.version = metrics::MetricVersion::kPdmsV1;
  const metrics::SceneScores lib = metrics::ScoreScene(core::ReadScene(scene), v1);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(j["versions"][1]["candidates"][i]["pdms"].template get<double>(),
              lib.candidates[i].epdms);
  const CliRun plain = Exec("score " + scene);
  EXPECT_EQ(nlohmann::json::parse(plain.out)["candidates"], j["versions"][0]["candidates"]);
  EXPECT_EQ(nlohmann::json::parse(plain.out)["metric"], "navsim-v2-epdms");
}

TEST_F(ScoreCli, MetricVersionsThatDoNotApplyAreRefused) {
  const std::string scene = WriteScene("scene.json");
  const std::string prev = WriteScene("prev.json", -5.0);
  const CliRun unknown = Exec("score " + scene + " --metric pdms");
  EXPECT_NE(unknown.status, 0);
  EXPECT_NE(unknown.err.find("unknown metric version 'pdms'"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("navsim-v2-epdms-pre151"), std::string::npos) << unknown.err;
  const CliRun no_ec = Exec("score " + scene + " --prev " + prev + " --metric navsim-v1-pdms");
  EXPECT_NE(no_ec.status, 0);
  EXPECT_NE(no_ec.err.find("has no extended comfort"), std::string::npos) << no_ec.err;
  const CliRun csv =
      Exec("score " + scene + " --metric navsim-v2-epdms,navsim-v1-pdms --format csv");
  EXPECT_NE(csv.status, 0);
  EXPECT_NE(csv.err.find("one metric version"), std::string::npos) << csv.err;
  EXPECT_TRUE(csv.out.empty());
}

TEST_F(ScoreCli, PrevWithOtherCandidateCountIsRefused) {
  const std::string scene = WriteScene("scene.json");
  const std::string prev = WriteScene("prev.json", -5.0, 4);
  const CliRun r = Exec("score " + scene + " --prev " + prev + " --out " + Path("out.json"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("prev.json: candidates"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("has 4 candidates"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Path("out.json")));
  EXPECT_TRUE(r.out.empty());
}

TEST_F(ScoreCli, MissingPdmClosedIsRefusedNamingTheField) {
  testing::SceneBuilder b(10.0);
  b.Candidates({testing::StraightTrajectory(10.0)});
  b.scene.pdm_closed.reset();
  core::WriteScene(b.scene, Path("scene.json"));
  const CliRun r = Exec("score " + Path("scene.json"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("scene.json: pdm_closed"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST_F(ScoreCli, AMissingCenterlineIsBuiltFromTheRouteOrRefusedNamingTheField) {
  testing::SceneBuilder b(10.0);
  b.Candidates({testing::StraightTrajectory(10.0)});
  b.scene.route.centerline.clear();
  core::WriteScene(b.scene, Path("scene.json"));
  const CliRun ok = Exec("score " + Path("scene.json"));
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_NE(ok.out.find("\"epdms\""), std::string::npos);
  // Without lane centre lines nothing can be built: an error, no score.
  for (core::Lane& lane : b.scene.map.lanes) lane.centerline.clear();
  core::WriteScene(b.scene, Path("bare.json"));
  const CliRun bare = Exec("score " + Path("bare.json"));
  EXPECT_EQ(bare.status, 2);
  EXPECT_NE(bare.err.find("bare.json: route.centerline"), std::string::npos) << bare.err;
  EXPECT_NE(bare.err.find("no lane of the route has a centerline"), std::string::npos) << bare.err;
  EXPECT_TRUE(bare.out.empty());
}

TEST_F(ScoreCli, BadInputGetsAClearErrorAndNoScore) {
  const CliRun missing = Exec("score " + Path("nope.json"));
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("nope.json: cannot open file"), std::string::npos) << missing.err;
  EXPECT_TRUE(missing.out.empty());

  const std::string scene = WriteScene("scene.json");
  std::string text = ReadAll(scene);
  text.replace(text.find("\"epdms-scene/1\""), 15, "\"epdms-scene/9\"");
  std::ofstream(Path("bad.json")) << text;
  const CliRun bad = Exec("score " + Path("bad.json"));
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("bad.json: format: unknown format 'epdms-scene/9'"), std::string::npos)
      << bad.err;

  const CliRun fmt = Exec("score " + scene + " --format xml");
  EXPECT_NE(fmt.status, 0);
  EXPECT_NE(fmt.err.find("xml"), std::string::npos);
  const CliRun threads = Exec("score " + scene + " --threads 0");
  EXPECT_NE(threads.status, 0);
}

TEST_F(ScoreCli, ScoresTheShippedExampleWithTheGtrsVocabulary) {
  const std::string example = std::string(GTRS_SOURCE_DIR) + "/data/examples/grid_city/scene.json";
  const std::string prev = std::string(GTRS_SOURCE_DIR) + "/data/examples/grid_city/prev.json";
  const CliRun r = Exec("score " + example + " --prev " + prev + " --threads 2 --format csv");
  ASSERT_EQ(r.status, 0) << r.err;
  int rows = -1, failing_tlc = 0;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line); ++rows) {
    if (rows < 0) continue;
    // index,nc,dac,ddc,tlc,...
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 11u) << line;
    failing_tlc += f[4] == "0";
    EXPECT_FALSE(f[9].empty()) << "EC missing in " << line;
  }
  EXPECT_EQ(rows, 8192);
  EXPECT_GT(failing_tlc, 100);  // the light at the junction turns red
}

// The same binary's `run` checks its choices before any work: each
// refusal names the option and the allowed values (every registered planner).
using RunCli = ScoreCli;

TEST_F(RunCli, RefusesUnknownChoicesNamingTheAllowedOnes) {
  const std::string suite = Path("missing-suite.json");
  CliRun r = Exec("run --suite " + suite + " --planner nope");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("--planner"), std::string::npos) << r.err;
  for (const char* name : {"pdm-closed", "pdm-closed-navsim", "constant-velocity", "expert",
                           "random-vocab", "gtrs-dense"})
    EXPECT_NE(r.err.find(name), std::string::npos) << name << " missing in: " << r.err;
  r = Exec("run --suite " + suite + " --mode open");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("--mode"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("closed-loop"), std::string::npos) << r.err;
  r = Exec("run --suite " + suite + " --traffic frozen");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("log-replay"), std::string::npos) << r.err;
  r = Exec("run --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("pdm-closed-navsim"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace gtrs
