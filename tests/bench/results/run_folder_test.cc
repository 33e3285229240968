#include "bench/results/run_folder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support/test_support.h"

namespace gtrs::bench::results {
namespace {

class RunFolderTest : public testing::TempDirTest {
 protected:
  static std::vector<sim::SceneRow> Rows() {
    sim::SceneRow a;
    a.token = "s1/a";
    a.scenario = "s1";
    a.group = "s1/a";
    a.scores.nc = 0.5;
    a.scores.ep = 0.1 + 0.2;  // not short in decimal
    a.scores.ec = 0.75;
    a.scores.epdms = 0.123456789012345678;
    sim::SceneRow f = a;
    f.token = "s1/f1";
    f.stage = 2;
    f.weight = 1.0 / 3.0;
    f.scores.ec.reset();
    f.planner_failure = true;
    f.failure = "threw: \"bad, very bad\"";
    return {a, f};
  }

  RunFolder Folder() const {
    RunFolder run;
    run.scenes = Rows();
    run.manifest = {{"suite", {{"name", "default"}, {"hash", "abc"}}},
                    {"planner", {{"name", "pdm-closed"}}},
                    {"options", {{"mode", "two-stage"}}}};
    run.summary = {{"scenes", 2}, {"epdms", 0.5}};
    run.timing = {{"sim_s", 1.0}};
    return run;
  }

  std::string Written() {
    const std::string dir = Temp("run");
    std::filesystem::create_directories(dir);
    WriteRunFolder(dir, Folder());
    return dir;
  }

  void Edit(const std::string& file, const std::string& from, const std::string& to) {
    const std::string path = Temp("run/" + file);
    std::string text = ReadAll(path);
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    std::ofstream(path) << text;
  }

  static std::string ReadAll(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
};

TEST_F(RunFolderTest, ReadsBackWhatItWroteExactly) {
  const std::string dir = Written();
  const RunFolder back = ReadRunFolder(dir);
  const std::vector<sim::SceneRow> rows = Rows();
  ASSERT_EQ(back.scenes.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const sim::SceneRow &x = rows[i], &y = back.scenes[i];
    EXPECT_EQ(y.token, x.token);
    EXPECT_EQ(y.stage, x.stage);
    EXPECT_EQ(y.weight, x.weight);  // bit for bit
    for (const metrics::MetricInfo& m : metrics::kMetrics)
      EXPECT_EQ(metrics::Get(y.scores, m.metric), metrics::Get(x.scores, m.metric)) << m.key;
    EXPECT_EQ(y.planner_failure, x.planner_failure);
    EXPECT_EQ(y.failure, x.failure);
  }
  EXPECT_EQ(back.manifest["planner"]["name"], "pdm-closed");
  // Written again, the files are the same bytes.
  const std::string again = Temp("again");
  std::filesystem::create_directories(again);
  WriteRunFolder(again, back);
  for (const char* f : {kScenesFile, kSummaryFile, kManifestFile, kTimingFile})
    EXPECT_EQ(ReadAll(again + "/" + f), ReadAll(dir + "/" + f)) << f;
}

TEST_F(RunFolderTest, ADamagedFolderIsRefusedNamingFileLineAndColumn) {
  const std::string dir = Written();
  Edit(kScenesFile, "0.5,", "half,");
  testing::ExpectInputError([&] { ReadRunFolder(dir); }, Temp("run/scenes.csv") + ":2",
                            {"column 'nc'", "half"});
  Edit(kScenesFile, "half,", "0.5,");
  Edit(kScenesFile, ",2,s1/a,", ",3,s1/a,");
  testing::ExpectInputError([&] { ReadRunFolder(dir); }, Temp("run/scenes.csv") + ":3",
                            {"column 'stage'"});
  Edit(kScenesFile, ",3,s1/a,", ",2,s1/a,");
  Edit(kScenesFile, ",navsim-v2-epdms,", ",navsim-v9,");
  testing::ExpectInputError([&] { ReadRunFolder(dir); },
                            Temp("run/scenes.csv") + ":2: column 'metric'",
                            {"unknown metric version 'navsim-v9'"});
  Edit(kScenesFile, ",navsim-v9,", ",navsim-v2-epdms,");
  Edit(kScenesFile, "token,scenario", "token,scene");
  testing::ExpectInputError([&] { ReadRunFolder(dir); }, Temp("run/scenes.csv") + ":1", {"header"});
  Edit(kScenesFile, "token,scene", "token,scenario");
  // A row cut short.
  std::string csv = ReadAll(Temp("run/scenes.csv"));
  std::ofstream(Temp("run/scenes.csv")) << csv.substr(0, csv.size() - 30);
  testing::ExpectInputError([&] { ReadRunFolder(dir); }, Temp("run/scenes.csv") + ":3",
                            {"columns"});
  std::ofstream(Temp("run/scenes.csv")) << csv;
  ASSERT_NO_THROW(ReadRunFolder(dir));
  // The summary counts another number of rows.
  Edit(kSummaryFile, "\"scenes\": 2", "\"scenes\": 3");
  testing::ExpectInputError([&] { ReadRunFolder(dir); }, Temp("run/summary.json"),
                            {"scenes is 3", "2 rows"});
  Edit(kSummaryFile, "\"scenes\": 3", "\"scenes\": 2");
  // Invalid JSON, a missing field, a missing file.
  const std::string manifest = ReadAll(Temp("run/manifest.json"));
  std::ofstream(Temp("run/manifest.json")) << manifest.substr(0, manifest.size() / 2);
  testing::ExpectInputError([&] { ReadRunFolder(dir); }, Temp("run/manifest.json"),
                            {"not valid JSON"});
  std::ofstream(Temp("run/manifest.json")) << manifest;
  Edit(kManifestFile, "\"hash\"", "\"hush\"");
  testing::ExpectInputError([&] { ReadRunFolder(dir); }, Temp("run/manifest.json") + ": suite.hash",
                            {"missing"});
  Edit(kManifestFile, "\"hush\"", "\"hash\"");
  std::filesystem::remove(Temp("run/timing.json"));
  testing::ExpectInputError([&] { ReadRunFolder(dir); }, Temp("run/timing.json"), {"missing"});
  testing::ExpectInputError([&] { ReadRunFolder(Temp("nowhere")); }, Temp("nowhere"),
                            {"not a folder"});
}

}  // namespace
}  // namespace gtrs::bench::results
