#pragma once

// The results store: every finished run, in one SQLite database (by
// default results/gtrs-bench.sqlite), so that runs can be listed, found by
// id and compared long after their folders are gone.
//
// - A run is recorded in one transaction (a killed writer leaves no part
//   of it); the database is in WAL mode with a busy timeout, so runs that
//   finish at once all land.
// - Its id is the first 12 hex digits of the SHA-256 of its four files:
//   recording the same folder again finds the run already there.
// - The schema is versioned (PRAGMA user_version) and migrated forward on
//   open; a database of a newer schema is refused.
// - Loading a run gives back the folder it was recorded from, byte for
//   byte (WriteRunFolder of it writes the same files).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bench/results/run_folder.h"

struct sqlite3;

namespace gtrs::bench::results {

inline constexpr const char* kDefaultStore = "results/gtrs-bench.sqlite";

// One line of `gtrs-bench runs`.
struct StoredRun {
  std::string id, recorded_at, started_at, revision;
  std::string suite_name, suite_version, suite_hash, metric_spec, mode, planner, checkpoint;
  std::string source;  // the folder it was recorded from
  int scenes = 0;
  std::optional<double> score;
  double wall_s = 0.0;
};

struct RunFilter {
  std::string suite, planner;  // exact names; empty: any
  int limit = 20;              // newest first; 0: all
};

// Now, in UTC, as 2026-12-20T17:54:48Z (what the store and timing.json record).
std::string UtcTimestamp();

// 12 hex digits of the SHA-256 of the run's files as WriteRunFolder writes them.
std::string RunId(const RunFolder& run);

class ResultsStore {
 public:
  static constexpr int kSchemaVersion = 3;

  // Opens (creating the file and its folder if needed) and migrates to
  // kSchemaVersion; `schema_version` < kSchemaVersion stops there (for
  // migration tests). Throws core::InputError naming the file.
  explicit ResultsStore(const std::string& path, int schema_version = kSchemaVersion);
  ~ResultsStore();
  ResultsStore(const ResultsStore&) = delete;
  ResultsStore& operator=(const ResultsStore&) = delete;

  int schema_version() const;
  const std::string& path() const { return path_; }

  // Records `run` (from folder `source`) and returns its id; `fresh` says
  // whether it was new. `after_row`, for tests, is called inside the
  // transaction after each scene row.
  std::string Record(const RunFolder& run, const std::string& source, bool* fresh = nullptr,
                     const std::function<void(int)>& after_row = {});
  std::vector<StoredRun> List(const RunFilter& filter) const;
  // The id of `id_or_prefix` (a whole id or a unique prefix); an unknown
  // one is refused listing the closest ids, an ambiguous one its matches.
  std::string Resolve(const std::string& id_or_prefix) const;
  RunFolder Load(const std::string& id) const;

 private:
  void Exec(const std::string& sql) const;
  void Migrate(int target);
  sqlite3* db_ = nullptr;
  std::string path_;
};

}  // namespace gtrs::bench::results
