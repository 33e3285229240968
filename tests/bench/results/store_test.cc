// The results store: round trip, ids, listing, migration, refusals,
// concurrent writers and a writer killed mid-run.

#include "bench/results/store.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "bench/run_command.h"
#include "tests/support/fake_suite.h"
#include "tests/support/test_support.h"

namespace gtrs::bench::results {
namespace {

using testing::Read;

class Store : public testing::TempDirTest {
 protected:
  // A run of the fake suite with `planner`, into folder `name`.
  RunFolder Run(const std::string& name, const std::string& planner = "pdm-closed") {
    RunArgs args;
    args.progress = false;
    args.planner = planner;
    args.out_dir = Temp(name);
    std::ostringstream out, progress;
    RunSuite(args, testing::FakeSuite(), testing::FakeSuiteFactory(), out, progress);
    return ReadRunFolder(Temp(name));
  }
  std::string Db() const { return Temp("store/gtrs-bench.sqlite"); }
};

TEST_F(Store, ARunComesBackAsTheFolderItWasRecordedFrom) {
  const RunFolder run = Run("a");
  ResultsStore store(Db());
  EXPECT_EQ(store.schema_version(), ResultsStore::kSchemaVersion);
  bool fresh = false;
  const std::string id = store.Record(run, Temp("a"), &fresh);
  EXPECT_TRUE(fresh);
  EXPECT_EQ(id, RunId(run));
  EXPECT_EQ(id.size(), 12u);
  WriteRunFolder(Temp("back"), store.Load(id));
  for (const char* f : {kManifestFile, kScenesFile, kSummaryFile, kTimingFile, kPlansFile})
    EXPECT_EQ(Read(Temp(std::string("back/") + f)), Read(Temp(std::string("a/") + f))) << f;
  EXPECT_FALSE(Read(Temp("a/plans.csv")).empty());
  // Recording the same folder again finds it.
  EXPECT_EQ(store.Record(run, Temp("a"), &fresh), id);
  EXPECT_FALSE(fresh);
  const std::vector<StoredRun> runs = store.List({});
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].suite_name, "fake");
  EXPECT_EQ(runs[0].suite_hash, "0123");
  EXPECT_EQ(runs[0].planner, "pdm-closed");
  EXPECT_EQ(runs[0].mode, "two-stage");
  EXPECT_EQ(runs[0].scenes, static_cast<int>(run.scenes.size()));
  EXPECT_EQ(*runs[0].score, run.summary["epdms"].get<double>());
  EXPECT_EQ(runs[0].started_at, run.timing["started_at"].get<std::string>());
  EXPECT_EQ(runs[0].source, Temp("a"));
}

TEST_F(Store, ScenesKeepTheirTagsMetricsAndFailures) {
  const RunFolder run = Run("a");
  ResultsStore store(Db());
  const std::string id = store.Record(run, Temp("a"));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(Db().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  ASSERT_EQ(
      sqlite3_prepare_v2(db,
                         "SELECT tags, metric, stage, grp, epdms FROM scenes WHERE run_id = ? "
                         "AND token = 's0/a'",
                         -1, &s, nullptr),
      SQLITE_OK);
  sqlite3_bind_text(s, 1, id.c_str(), -1, SQLITE_TRANSIENT);
  ASSERT_EQ(sqlite3_step(s), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(s, 0)), "even,fake");
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(s, 1)), "navsim-v2-epdms");
  EXPECT_EQ(sqlite3_column_int(s, 2), 1);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(s, 3)), "s0/a");
  sqlite3_finalize(s);
  sqlite3_close(db);
}

TEST_F(Store, ListsFilterAndResolvesPrefixes) {
  ResultsStore store(Db());
  const std::string a = store.Record(Run("a"), "a");
  const std::string b = store.Record(Run("b", "constant-velocity"), "b");
  EXPECT_EQ(store.List({}).size(), 2u);
  RunFilter only_cv;
  only_cv.planner = "constant-velocity";
  ASSERT_EQ(store.List(only_cv).size(), 1u);
  EXPECT_EQ(store.List(only_cv)[0].id, b);
  RunFilter other_suite;
  other_suite.suite = "bologna";
  EXPECT_TRUE(store.List(other_suite).empty());
  RunFilter one;
  one.limit = 1;
  EXPECT_EQ(store.List(one).size(), 1u);
  EXPECT_EQ(store.Resolve(a), a);
  size_t k = 0;
  while (a[k] == b[k]) ++k;
  EXPECT_EQ(store.Resolve(a.substr(0, k + 1)), a);  // the shortest unique prefix
  // An unknown id lists the closest ones.
  std::string wrong = a;
  wrong[11] = wrong[11] == '0' ? '1' : '0';
  testing::ExpectInputError([&] { store.Resolve(wrong); }, Db(), {"no run '" + wrong + "'", a});
}

TEST_F(Store, AnOlderSchemaIsMigratedAndANewerOneRefused) {
  const RunFolder run = Run("a");
  std::string id;
  {
    ResultsStore v1(Db(), 1);
    EXPECT_EQ(v1.schema_version(), 1);
    id = v1.Record(run, "a");
  }
  {
    ResultsStore now(Db());
    EXPECT_EQ(now.schema_version(), ResultsStore::kSchemaVersion);
    EXPECT_EQ(ScenesCsv(now.Load(id).scenes), ScenesCsv(run.scenes));
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(Db().c_str(), &db), SQLITE_OK);
  int indices = 0;
  sqlite3_exec(
      db, "SELECT count(*) FROM sqlite_master WHERE type = 'index' AND name LIKE 'runs_by_%'",
      [](void* n, int, char** v, char**) {
        *static_cast<int*>(n) = std::atoi(v[0]);
        return 0;
      },
      &indices, nullptr);
  EXPECT_EQ(indices, 2);
  // Version 3 added the plans; a run recorded at version 1 has none.
  EXPECT_TRUE(ResultsStore(Db()).Load(id).plans.empty());
  ASSERT_EQ(sqlite3_exec(db, "PRAGMA user_version = 99", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  testing::ExpectInputError([&] { ResultsStore s(Db()); }, Db(), {"schema version 99", "newer"});
}

TEST_F(Store, AFileThatIsNoDatabaseIsRefusedNamingIt) {
  std::filesystem::create_directories(Temp("store"));
  std::ofstream(Db()) << "manifest.json is not a database, and neither is this file\n";
  testing::ExpectInputError([&] { ResultsStore s(Db()); }, Db(), {"not a database"});
}

TEST_F(Store, RunsFinishingAtOnceBothLand) {
  const RunFolder a = Run("a"), b = Run("b", "constant-velocity");
  ResultsStore(Db()).List({});  // the schema exists before the race
  std::vector<pid_t> children;
  for (const RunFolder* run : {&a, &b}) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        ResultsStore store(Db());
        // Slow writers, so that the two transactions overlap.
        store.Record(*run, "x", nullptr, [](int) { usleep(2000); });
        _exit(0);
      } catch (...) {
        _exit(1);
      }
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  const std::vector<StoredRun> runs = ResultsStore(Db()).List({});
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(ResultsStore(Db()).Load(RunId(a)).scenes.size(), a.scenes.size());
  EXPECT_EQ(ResultsStore(Db()).Load(RunId(b)).scenes.size(), b.scenes.size());
}

TEST_F(Store, AWriterKilledMidRunLeavesNoPartOfIt) {
  const RunFolder run = Run("a");
  ResultsStore(Db()).List({});
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ResultsStore store(Db());
    store.Record(run, "a", nullptr, [](int row) {
      if (row == 5) raise(SIGKILL);
    });
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  ResultsStore store(Db());
  EXPECT_TRUE(store.List({}).empty());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(Db().c_str(), &db), SQLITE_OK);
  int rows = -1;
  sqlite3_exec(
      db, "SELECT count(*) FROM scenes",
      [](void* n, int, char** v, char**) {
        *static_cast<int*>(n) = std::atoi(v[0]);
        return 0;
      },
      &rows, nullptr);
  sqlite3_close(db);
  EXPECT_EQ(rows, 0);
  // And the store takes the run afterwards.
  bool fresh = false;
  store.Record(run, "a", &fresh);
  EXPECT_TRUE(fresh);
}

}  // namespace
}  // namespace gtrs::bench::results
