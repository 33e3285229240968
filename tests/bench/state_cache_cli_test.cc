// Cached handover states end to end, as a user runs them: `gtrs-bench
// cache` fills the cache, and `run` gives the same bytes with the cache,
// without it (--no-cache) and after a damaged entry was rebuilt, for 1 and
// 2 jobs, two-stage and closed loop.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/test_support.h"

namespace gtrs::bench {
namespace {

using testing::Read;
using testing::Shell;

class StateCacheCli : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    // A signalised junction and a crossing with person flows, from the
    // shipped networks; one follow-up each keeps the runs short.
    const std::string net = std::string(GTRS_SOURCE_DIR) + "/scenarios/networks/";
    std::ofstream(Temp("suite.json")) << R"({"format": "gtrs-suite/1", "name": "cache-test",
  "defaults": {"additional": [")" + net + R"(vtypes.add.xml"], "seed": 1, "followups": 1,
               "duration_s": 4.0, "ego": {"vehicle_id": "ego", "depart_lane": 0,
               "depart_pos_m": 40.0, "depart_speed_mps": 8.0}},
  "scenarios": [
    {"name": "signal", "net": ")" + net + R"(grid3/grid3.net.xml",
     "routes": [")" + net + R"(grid3/flows.rou.xml"],
     "ego": {"route": ["A1B1", "B1C1", "C1right1"], "depart_s": 64.0}, "t0_s": 68.0},
    {"name": "crossing", "net": ")" + net + R"(crossings/crossings.net.xml",
     "routes": [")" + net + R"(crossings/cars.rou.xml", ")" +
                                             net + R"(crossings/persons.rou.xml"],
     "ego": {"route": ["A1B1", "B1B0", "B0bottom1"], "depart_s": 60.0, "depart_lane": 1,
             "depart_pos_m": 30.0}, "t0_s": 64.0}]})";
  }

  std::pair<int, std::string> Bench(const std::string& args) const {
    return Shell(std::string(GTRS_BENCH_BINARY) + " " + args + " --no-progress");
  }
  std::string Cache() const { return " --cache-dir " + Temp("cache"); }
  // A run of the suite into `out`; its output must say no harness failed.
  void Run(const std::string& out, const std::string& flags) const {
    const auto [status, text] =
        Bench("run --suite " + Temp("suite.json") + " --no-db --out " + Temp(out) + " " + flags);
    ASSERT_EQ(status, 0) << text;
    EXPECT_NE(text.find("2 scenarios, 0 harness failures"), std::string::npos) << text;
  }
  void ExpectSameResults(const std::string& a, const std::string& b) const {
    for (const char* f : {"scenes.csv", "summary.json", "plans.csv"}) {
      const std::string x = Read(Temp(a + "/" + f));
      EXPECT_FALSE(x.empty()) << a << "/" << f;
      EXPECT_EQ(x, Read(Temp(b + "/" + f))) << a << " and " << b << ": " << f;
    }
  }
};

TEST_F(StateCacheCli, CachedUncachedAndRebuiltRunsGiveTheSameBytes) {
  auto [status, text] = Bench("cache --suite " + Temp("suite.json") + " --check" + Cache());
  EXPECT_EQ(status, 0) << text;
  EXPECT_NE(text.find("2 scenarios: 0 cached, 2 missing"), std::string::npos) << text;

  Run("uncached", "--no-cache --jobs 1");
  EXPECT_TRUE(std::filesystem::is_empty(Temp("cache"))) << "--no-cache stores nothing";

  std::tie(status, text) = Bench("cache --suite " + Temp("suite.json") + " --jobs 2" + Cache());
  EXPECT_EQ(status, 0) << text;
  EXPECT_NE(text.find("crossing  computed (was missing)"), std::string::npos) << text;
  std::tie(status, text) = Bench("cache --suite " + Temp("suite.json") + Cache());
  EXPECT_NE(text.find("2 scenarios: 2 cached"), std::string::npos) << text;

  Run("cached", "--jobs 2" + Cache());
  ExpectSameResults("uncached", "cached");

  // A damaged entry is said so, rebuilt by the run and the bytes stay.
  const std::string entry = Temp("cache/crossing.state.xml");
  const std::string good = Read(entry);
  ASSERT_FALSE(good.empty());
  std::ofstream(entry) << good.substr(0, good.size() - 100);
  std::tie(status, text) = Bench("cache --suite " + Temp("suite.json") + " --check" + Cache());
  EXPECT_NE(text.find("crossing  damaged: its trailer is cut short"), std::string::npos) << text;
  Run("rebuilt", "--jobs 1" + Cache());
  ExpectSameResults("uncached", "rebuilt");
  EXPECT_EQ(Read(entry), good) << "the rebuilt entry is the same state";

  // Closed loop: the drive starts from the same handover state.
  Run("closed-uncached", "--mode closed-loop --no-cache --jobs 2");
  Run("closed-cached", "--mode closed-loop --jobs 1" + Cache());
  ExpectSameResults("closed-uncached", "closed-cached");
}

TEST_F(StateCacheCli, ConflictingOrUnusableCacheFlagsAreRefused) {
  auto [status, text] =
      Bench("run --suite " + Temp("suite.json") + " --no-cache" + Cache() + " --no-db");
  EXPECT_NE(status, 0);
  EXPECT_NE(text.find("excludes"), std::string::npos) << text;
  std::tie(status, text) = Bench("cache --suite " + Temp("suite.json") + " --no-cache");
  EXPECT_EQ(status, 2) << text;
  EXPECT_NE(text.find("--no-cache: the cache command fills the cache"), std::string::npos) << text;
  std::ofstream(Temp("file")) << "not a folder";
  std::tie(status, text) = Bench("run --suite " + Temp("suite.json") + " --cache-dir " +
                                 Temp("file") + "/states --no-db --out " + Temp("x"));
  EXPECT_EQ(status, 2) << text;
  EXPECT_NE(text.find("cannot create the folder"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(Temp("x")));
}

}  // namespace
}  // namespace gtrs::bench
