#include "bench/results/store.h"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>

#include "core/error.h"
#include "core/sha256.h"

namespace gtrs::bench::results {

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

// The scene columns after the leading ones, one per metric (kMetrics order).
std::string MetricColumns(const char* suffix) {
  std::string s;
  for (const metrics::MetricInfo& m : metrics::kMetrics)
    s += std::string(", ") + m.key + (m.metric == metrics::Metric::kEc ? " REAL" : suffix);
  return s;
}

// Schema steps: step k takes user_version k-1 to k.
std::vector<std::string> SchemaSteps() {
  return {
      // 1: runs and their scene rows.
      "CREATE TABLE runs ("
      " id TEXT PRIMARY KEY, recorded_at TEXT NOT NULL, started_at TEXT, revision TEXT NOT NULL,"
      " suite_name TEXT NOT NULL, suite_version TEXT, suite_hash TEXT NOT NULL,"
      " metric_spec TEXT NOT NULL, mode TEXT NOT NULL, planner TEXT NOT NULL,"
      " planner_config TEXT NOT NULL, checkpoint_sha256 TEXT, options TEXT NOT NULL, views TEXT,"
      " seeds TEXT, score REAL, scenes INTEGER NOT NULL, wall_s REAL, source TEXT,"
      " manifest TEXT NOT NULL, summary TEXT NOT NULL, timing TEXT NOT NULL);"
      "CREATE TABLE scenes ("
      " run_id TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE, seq INTEGER NOT NULL,"
      " token TEXT NOT NULL, scenario TEXT NOT NULL, tags TEXT NOT NULL, stage INTEGER NOT NULL,"
      " grp TEXT NOT NULL, weight REAL NOT NULL, metric TEXT NOT NULL" +
          MetricColumns(" REAL NOT NULL") +
          ", failure_kind TEXT, failure TEXT, PRIMARY KEY (run_id, seq));",
      // 2: the lookups `runs --suite/--planner` and per-token queries make.
      "CREATE INDEX runs_by_suite ON runs (suite_name, recorded_at);"
      "CREATE INDEX runs_by_planner ON runs (planner, recorded_at);"
      "CREATE INDEX scenes_by_token ON scenes (run_id, token);",
      // 3: each scene's plan (plans.csv); runs recorded before have none.
      "CREATE TABLE plans ("
      " run_id TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE, seq INTEGER NOT NULL,"
      " token TEXT NOT NULL, interval REAL NOT NULL, poses BLOB NOT NULL,"
      " PRIMARY KEY (run_id, seq));",
  };
}

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& where)
      : db_(db), where_(where) {
    Check(sqlite3_prepare_v2(db, sql.c_str(), -1, &s_, nullptr));
  }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  void Bind(int i, const std::string& v) {
    Check(sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  void Bind(int i, double v) { Check(sqlite3_bind_double(s_, i, v)); }
  void Bind(int i, int64_t v) { Check(sqlite3_bind_int64(s_, i, v)); }
  void BindNull(int i) { Check(sqlite3_bind_null(s_, i)); }
  void BindBlob(int i, const void* data, size_t bytes) {
    Check(sqlite3_bind_blob(s_, i, data, static_cast<int>(bytes), SQLITE_TRANSIENT));
  }
  std::vector<double> Doubles(int i) const {
    const auto* p = static_cast<const double*>(sqlite3_column_blob(s_, i));
    const size_t n = static_cast<size_t>(sqlite3_column_bytes(s_, i)) / sizeof(double);
    return p ? std::vector<double>(p, p + n) : std::vector<double>{};
  }
  // True while there is a row.
  bool Step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    Check(rc == SQLITE_DONE ? SQLITE_OK : rc);
    return false;
  }
  void Reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  std::string Text(int i) const {
    const auto* t = sqlite3_column_text(s_, i);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  double Real(int i) const { return sqlite3_column_double(s_, i); }
  int64_t Int(int i) const { return sqlite3_column_int64(s_, i); }
  bool Null(int i) const { return sqlite3_column_type(s_, i) == SQLITE_NULL; }

 private:
  void Check(int rc) const {
    if (rc != SQLITE_OK)
      throw core::InputError(where_, std::string("database: ") + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
  std::string where_;
};

}  // namespace

std::string UtcTimestamp() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

namespace {

// The checkpoint's identity: every "*sha256" field of the planner's
// configuration, "key=hash" joined.
std::string Checkpoint(const ordered_json& config) {
  std::string out;
  if (!config.is_object()) return out;
  for (const auto& [k, v] : config.items()) {
    if (v.is_object()) {
      const std::string inner = Checkpoint(v);
      if (!inner.empty()) out += (out.empty() ? "" : ";") + inner;
    } else if (v.is_string() && k.size() >= 6 && k.compare(k.size() - 6, 6, "sha256") == 0) {
      out += (out.empty() ? "" : ";") + k + "=" + v.get<std::string>();
    }
  }
  return out;
}

std::string Tags(const ordered_json& manifest, const std::string& scenario) {
  std::string out;
  if (manifest.contains("tags") && manifest["tags"].contains(scenario))
    for (const auto& t : manifest["tags"][scenario])
      if (t.is_string()) out += (out.empty() ? "" : ",") + t.get<std::string>();
  return out;
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

ordered_json ParseStored(const std::string& text, const std::string& where) {
  try {
    return ordered_json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw core::InputError(where, std::string("stored JSON does not parse: ") + e.what());
  }
}

}  // namespace

std::string RunId(const RunFolder& run) {
  core::Sha256 h;
  h.Update(run.manifest.dump(1));
  h.Update(ScenesCsv(run.scenes));
  h.Update(run.summary.dump(1));
  h.Update(run.timing.dump(1));
  return h.HexDigest().substr(0, 12);
}

ResultsStore::ResultsStore(const std::string& path, int schema_version) : path_(path) {
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) fs::create_directories(parent, ec);
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw core::InputError(path, "cannot open the results store: " + msg);
  }
  try {
    sqlite3_busy_timeout(db_, 60000);
    Exec("PRAGMA foreign_keys = ON");
    {
      Statement wal(db_, "PRAGMA journal_mode = WAL", path_);
      wal.Step();
    }
    Migrate(schema_version);
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

ResultsStore::~ResultsStore() { sqlite3_close(db_); }

void ResultsStore::Exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw core::InputError(path_, "database: " + msg);
  }
}

int ResultsStore::schema_version() const {
  Statement s(db_, "PRAGMA user_version", path_);
  s.Step();
  return static_cast<int>(s.Int(0));
}

void ResultsStore::Migrate(int target) {
  const std::vector<std::string> steps = SchemaSteps();
  // One writer at a time migrates; the others find it done.
  Exec("BEGIN IMMEDIATE");
  try {
    const int have = schema_version();
    if (have > kSchemaVersion)
      throw core::InputError(path_, "results store of schema version " + std::to_string(have) +
                                        ", newer than this gtrs-bench's (" +
                                        std::to_string(kSchemaVersion) +
                                        "): use a newer gtrs-bench");
    for (int v = have + 1; v <= target; ++v) {
      Exec(steps[static_cast<size_t>(v - 1)]);
      Exec("PRAGMA user_version = " + std::to_string(v));
    }
    Exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::string ResultsStore::Record(const RunFolder& run, const std::string& source, bool* fresh,
                                 const std::function<void(int)>& after_row) {
  const std::string id = RunId(run);
  Exec("BEGIN IMMEDIATE");
  try {
    {
      Statement have(db_, "SELECT 1 FROM runs WHERE id = ?", path_);
      have.Bind(1, id);
      if (have.Step()) {
        Exec("COMMIT");
        if (fresh) *fresh = false;
        return id;
      }
    }
    const ordered_json& m = run.manifest;
    const ordered_json planner_config = m["planner"].value("config", ordered_json::object());
    Statement ins(
        db_,
        "INSERT INTO runs (id, recorded_at, started_at, revision, suite_name, suite_version,"
        " suite_hash, metric_spec, mode, planner, planner_config, checkpoint_sha256, options,"
        " views, seeds, score, scenes, wall_s, source, manifest, summary, timing)"
        " VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
        path_);
    int k = 1;
    ins.Bind(k++, id);
    ins.Bind(k++, UtcTimestamp());
    ins.Bind(k++, run.timing.value("started_at", ""));
    ins.Bind(k++, m.value("harness_revision", "unknown"));
    ins.Bind(k++, m["suite"].value("name", ""));
    ins.Bind(k++, m["suite"].contains("version") ? m["suite"]["version"].dump() : "");
    ins.Bind(k++, m["suite"].value("hash", ""));
    ins.Bind(k++, m.value("metric_spec", ""));
    ins.Bind(k++, m["options"].value("mode", ""));
    ins.Bind(k++, m["planner"].value("name", ""));
    ins.Bind(k++, planner_config.dump());
    ins.Bind(k++, Checkpoint(planner_config));
    ins.Bind(k++, m["options"].dump());
    ins.Bind(k++, m.value("views", ordered_json()).dump());
    ins.Bind(k++, m.value("seeds", ordered_json()).dump());
    if (run.summary.contains("epdms") && run.summary["epdms"].is_number())
      ins.Bind(k++, run.summary["epdms"].get<double>());
    else
      ins.BindNull(k++);
    ins.Bind(k++, static_cast<int64_t>(run.scenes.size()));
    ins.Bind(k++, run.timing.value("wall_s", 0.0));
    ins.Bind(k++, source);
    ins.Bind(k++, m.dump(1));
    ins.Bind(k++, run.summary.dump(1));
    ins.Bind(k++, run.timing.dump(1));
    ins.Step();

    std::string cols = "run_id, seq, token, scenario, tags, stage, grp, weight, metric";
    std::string marks = "?,?,?,?,?,?,?,?,?";
    for (const metrics::MetricInfo& mi : metrics::kMetrics) {
      cols += std::string(", ") + mi.key;
      marks += ",?";
    }
    Statement row(
        db_, "INSERT INTO scenes (" + cols + ", failure_kind, failure) VALUES (" + marks + ",?,?)",
        path_);
    for (size_t i = 0; i < run.scenes.size(); ++i) {
      const sim::SceneRow& r = run.scenes[i];
      int c = 1;
      row.Bind(c++, id);
      row.Bind(c++, static_cast<int64_t>(i));
      row.Bind(c++, r.token);
      row.Bind(c++, r.scenario);
      row.Bind(c++, Tags(m, r.scenario));
      row.Bind(c++, static_cast<int64_t>(r.stage));
      row.Bind(c++, r.group);
      row.Bind(c++, r.weight);
      row.Bind(c++, std::string(metrics::VersionInfo(r.metric).name));
      for (const metrics::MetricInfo& mi : metrics::kMetrics) {
        const std::optional<double> v = metrics::Get(r.scores, mi.metric);
        if (v)
          row.Bind(c++, *v);
        else
          row.BindNull(c++);
      }
      if (r.planner_failure)
        row.Bind(c++, std::string("planner"));
      else
        row.BindNull(c++);
      row.Bind(c++, r.failure);
      row.Step();
      row.Reset();
      if (after_row) after_row(static_cast<int>(i));
    }
    // Poses as raw doubles (x, y, heading per pose): exact, and compact. A
    // store held at an older schema (as migration tests hold one) has no
    // plans table.
    if (schema_version() >= 3) {
      Statement plan(
          db_, "INSERT INTO plans (run_id, seq, token, interval, poses) VALUES (?,?,?,?,?)", path_);
      for (size_t i = 0; i < run.plans.size(); ++i) {
        const sim::PlanRecord& p = run.plans[i];
        std::vector<double> flat;
        for (const core::Pose2& q : p.plan.poses) flat.insert(flat.end(), {q.x, q.y, q.heading});
        plan.Bind(1, id);
        plan.Bind(2, static_cast<int64_t>(i));
        plan.Bind(3, p.token);
        plan.Bind(4, p.plan.interval);
        plan.BindBlob(5, flat.data(), flat.size() * sizeof(double));
        plan.Step();
        plan.Reset();
      }
    }
    Exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  if (fresh) *fresh = true;
  return id;
}

std::vector<StoredRun> ResultsStore::List(const RunFilter& f) const {
  std::string sql =
      "SELECT id, recorded_at, started_at, revision, suite_name, suite_version, suite_hash,"
      " metric_spec, mode, planner, checkpoint_sha256, source, scenes, score, wall_s FROM runs"
      " WHERE (?1 = '' OR suite_name = ?1) AND (?2 = '' OR planner = ?2)"
      " ORDER BY recorded_at DESC, rowid DESC";
  if (f.limit > 0) sql += " LIMIT " + std::to_string(f.limit);
  Statement s(db_, sql, path_);
  s.Bind(1, f.suite);
  s.Bind(2, f.planner);
  std::vector<StoredRun> out;
  while (s.Step()) {
    StoredRun r;
    int k = 0;
    r.id = s.Text(k++);
    r.recorded_at = s.Text(k++);
    r.started_at = s.Text(k++);
    r.revision = s.Text(k++);
    r.suite_name = s.Text(k++);
    r.suite_version = s.Text(k++);
    r.suite_hash = s.Text(k++);
    r.metric_spec = s.Text(k++);
    r.mode = s.Text(k++);
    r.planner = s.Text(k++);
    r.checkpoint = s.Text(k++);
    r.source = s.Text(k++);
    r.scenes = static_cast<int>(s.Int(k++));
    if (!s.Null(k)) r.score = s.Real(k);
    ++k;
    r.wall_s = s.Real(k++);
    out.push_back(std::move(r));
  }
  return out;
}

std::string ResultsStore::Resolve(const std::string& key) const {
  std::vector<std::string> ids, matches;
  Statement s(db_, "SELECT id FROM runs ORDER BY recorded_at DESC, rowid DESC", path_);
  while (s.Step()) ids.push_back(s.Text(0));
  for (const std::string& id : ids) {
    if (id == key) return id;
    if (!key.empty() && id.compare(0, key.size(), key) == 0) matches.push_back(id);
  }
  if (matches.size() == 1) return matches.front();
  const auto list = [](const std::vector<std::string>& v) {
    std::string out;
    for (size_t i = 0; i < v.size() && i < 5; ++i) out += (out.empty() ? "" : ", ") + v[i];
    return out;
  };
  if (matches.size() > 1)
    throw core::InputError(path_, "run id '" + key + "' is ambiguous: " + list(matches) +
                                      (matches.size() > 5 ? ", ..." : ""));
  if (ids.empty()) throw core::InputError(path_, "no run '" + key + "': the store holds no runs");
  std::stable_sort(ids.begin(), ids.end(), [&](const std::string& a, const std::string& b) {
    return EditDistance(key, a) < EditDistance(key, b);
  });
  ids.resize(std::min<size_t>(ids.size(), 3));
  throw core::InputError(
      path_, "no run '" + key + "'; closest: " + list(ids) + " (gtrs-bench runs lists them)");
}

RunFolder ResultsStore::Load(const std::string& id) const {
  const std::string where = path_ + ": run " + id;
  RunFolder run;
  {
    Statement s(db_, "SELECT manifest, summary, timing FROM runs WHERE id = ?", path_);
    s.Bind(1, id);
    core::Require(s.Step(), where, "not in the store");
    run.manifest = ParseStored(s.Text(0), where + " manifest");
    run.summary = ParseStored(s.Text(1), where + " summary");
    run.timing = ParseStored(s.Text(2), where + " timing");
  }
  std::string cols = "token, scenario, stage, grp, weight, metric";
  for (const metrics::MetricInfo& mi : metrics::kMetrics) cols += std::string(", ") + mi.key;
  Statement s(
      db_, "SELECT " + cols + ", failure_kind, failure FROM scenes WHERE run_id = ? ORDER BY seq",
      path_);
  s.Bind(1, id);
  while (s.Step()) {
    sim::SceneRow r;
    int k = 0;
    r.token = s.Text(k++);
    r.scenario = s.Text(k++);
    r.stage = static_cast<int>(s.Int(k++));
    r.group = s.Text(k++);
    r.weight = s.Real(k++);
    r.metric = metrics::ParseMetricVersion(s.Text(k++), where + ": scene " + r.token);
    for (const metrics::MetricInfo& mi : metrics::kMetrics) {
      metrics::Set(r.scores, mi.metric,
                   s.Null(k) ? std::nullopt : std::optional<double>(s.Real(k)));
      ++k;
    }
    r.planner_failure = s.Text(k++) == "planner";
    r.failure = s.Text(k++);
    run.scenes.push_back(std::move(r));
  }
  Statement p(db_, "SELECT token, interval, poses FROM plans WHERE run_id = ? ORDER BY seq", path_);
  p.Bind(1, id);
  while (p.Step()) {
    sim::PlanRecord r;
    r.token = p.Text(0);
    r.plan.interval = p.Real(1);
    const std::vector<double> flat = p.Doubles(2);
    for (size_t k = 0; k + 2 < flat.size(); k += 3)
      r.plan.poses.push_back({flat[k], flat[k + 1], flat[k + 2]});
    run.plans.push_back(std::move(r));
  }
  return run;
}

}  // namespace gtrs::bench::results
