#include "core/store.h"

#include <signal.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <ctime>

#include "core/error.h"
#include "core/store_schema.h"

namespace tubescope {

std::string ToString(FrameStatus s) {
  switch (s) {
    case FrameStatus::kPending:
      return "pending";
    case FrameStatus::kDone:
      return "done";
    case FrameStatus::kFailed:
      return "failed";
  }
  return "?";
}
std::string ToString(Method m) { return m == Method::kCorrected ? "corrected" : "uncorrected"; }
std::string ToString(Estimator e) { return e == Estimator::kMesh ? "mesh" : "fit"; }
std::string ToString(RunStatus s) {
  switch (s) {
    case RunStatus::kRunning:
      return "running";
    case RunStatus::kFinished:
      return "finished";
    case RunStatus::kFailed:
      return "failed";
    case RunStatus::kInterrupted:
      return "interrupted";
  }
  return "?";
}
std::string ToString(Verdict v) {
  switch (v) {
    case Verdict::kGood:
      return "good";
    case Verdict::kMarginal:
      return "marginal";
    case Verdict::kBad:
      return "bad";
  }
  return "?";
}

namespace {

FrameStatus ParseFrameStatus(const std::string& s) {
  if (s == "done") return FrameStatus::kDone;
  if (s == "failed") return FrameStatus::kFailed;
  return FrameStatus::kPending;
}
RunStatus ParseRunStatus(const std::string& s) {
  if (s == "finished") return RunStatus::kFinished;
  if (s == "failed") return RunStatus::kFailed;
  if (s == "interrupted") return RunStatus::kInterrupted;
  return RunStatus::kRunning;
}
Verdict ParseVerdict(const std::string& s) {
  if (s == "marginal") return Verdict::kMarginal;
  if (s == "bad") return Verdict::kBad;
  return Verdict::kGood;
}

std::string NowUtc() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

// A prepared statement; binds by position (1-based), steps, reads columns.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& db_name, const char* sql) : db_(db), name_(db_name) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) Fail(sql);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int i, std::int64_t v) {
    Check(sqlite3_bind_int64(stmt_, i, v));
    return *this;
  }
  Statement& Bind(int i, int v) { return Bind(i, static_cast<std::int64_t>(v)); }
  Statement& Bind(int i, double v) {
    Check(sqlite3_bind_double(stmt_, i, v));
    return *this;
  }
  Statement& Bind(int i, const std::string& v) {
    Check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Statement& BindNull(int i) {
    Check(sqlite3_bind_null(stmt_, i));
    return *this;
  }
  template <typename T>
  Statement& Bind(int i, const std::optional<T>& v) {
    return v ? Bind(i, *v) : BindNull(i);
  }

  // true while a row is available
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    Fail(sqlite3_sql(stmt_));
  }
  void Run() {
    while (Step()) {
    }
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }

  std::int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Real(int col) const { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string Text(int col) const {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  std::optional<double> OptReal(int col) const {
    return IsNull(col) ? std::nullopt : std::optional<double>(Real(col));
  }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK) Fail(sqlite3_sql(stmt_));
  }
  [[noreturn]] void Fail(const char* sql) const {
    std::string s = sql ? sql : "";
    for (char& c : s) {
      if (c == '\n') c = ' ';
    }
    if (s.size() > 120) s = s.substr(0, 117) + "...";
    throw StoreError(name_ + ": SQLite error '" + sqlite3_errmsg(db_) + "' in: " + s);
  }
  sqlite3* db_;
  std::string name_;
  sqlite3_stmt* stmt_ = nullptr;
};

void Exec(sqlite3* db, const std::string& name, const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : sqlite3_errmsg(db);
    sqlite3_free(err);
    std::string s = sql;
    for (char& c : s) {
      if (c == '\n') c = ' ';
    }
    if (s.size() > 120) s = s.substr(0, 117) + "...";
    throw StoreError(name + ": SQLite error '" + msg + "' in: " + s);
  }
}

int UserVersion(sqlite3* db, const std::string& name) {
  Statement st(db, name, "PRAGMA user_version");
  return st.Step() ? static_cast<int>(st.Int(0)) : 0;
}

// Columns: frame, timestamp_s, status, reason, run_id.
FrameRow ReadFrameRow(const Statement& st) {
  FrameRow r;
  r.frame = static_cast<int>(st.Int(0));
  r.timestamp_s = st.Real(1);
  r.status = ParseFrameStatus(st.Text(2));
  r.reason = st.Text(3);
  if (!st.IsNull(4)) r.run_id = st.Int(4);
  return r;
}

FrameCounts CountFrameStatuses(sqlite3* db, const std::string& name) {
  FrameCounts c;
  Statement st(db, name, "SELECT status, COUNT(*) FROM frames GROUP BY status");
  while (st.Step()) {
    const int n = static_cast<int>(st.Int(1));
    switch (ParseFrameStatus(st.Text(0))) {
      case FrameStatus::kPending:
        c.pending += n;
        break;
      case FrameStatus::kDone:
        c.done += n;
        break;
      case FrameStatus::kFailed:
        c.failed += n;
        break;
    }
  }
  return c;
}

bool ProcessAlive(int pid) { return pid > 0 && (kill(pid, 0) == 0 || errno == EPERM); }

}  // namespace

struct Store::Impl {
  std::filesystem::path path;
  std::string name;
  sqlite3* db = nullptr;

  ~Impl() {
    if (db) sqlite3_close_v2(db);
  }

  // BEGIN IMMEDIATE ... COMMIT, rolled back if the body throws.
  template <typename F>
  void Transaction(F&& body) {
    Exec(db, name, "BEGIN IMMEDIATE");
    try {
      body();
      Exec(db, name, "COMMIT");
    } catch (...) {
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }

  void ClearFrameResults(int frame) {
    const int version = UserVersion(db, name);
    Statement(db, name, "DELETE FROM measurements WHERE frame = ?").Bind(1, frame).Run();
    Statement(db, name, "DELETE FROM stage_timings WHERE frame = ?").Bind(1, frame).Run();
    if (version >= 2) {
      Statement(db, name, "DELETE FROM artifacts WHERE frame = ?").Bind(1, frame).Run();
      Statement(db, name, "DELETE FROM stagger WHERE frame = ?").Bind(1, frame).Run();
    }
    if (version >= 3) {
      Statement(db, name, "DELETE FROM cylinders WHERE frame = ?").Bind(1, frame).Run();
    }
  }

  void SetFrameStatus(int frame, FrameStatus status, std::optional<std::int64_t> run_id,
                      const std::string& reason) {
    Statement st(db, name,
                 "UPDATE frames SET status = ?, reason = ?, run_id = ?, updated_utc = ? "
                 "WHERE frame = ?");
    st.Bind(1, ToString(status)).Bind(2, reason).Bind(3, run_id).Bind(4, NowUtc()).Bind(5, frame);
    st.Run();
    if (sqlite3_changes(db) != 1) {
      throw StoreError(name + ": frame " + std::to_string(frame) +
                       " is not registered (RegisterFrames first)");
    }
  }
};

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Store::~Store() = default;

int Store::LatestSchemaVersion() { return internal::Migrations().back().version; }

std::unique_ptr<Store> Store::Open(const std::filesystem::path& path, const Options& options) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->name = path.string();
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  if (sqlite3_open_v2(impl->name.c_str(), &impl->db, flags, nullptr) != SQLITE_OK) {
    std::string msg = impl->db ? sqlite3_errmsg(impl->db) : "out of memory";
    throw StoreError(impl->name + ": cannot open database: " + msg);
  }
  sqlite3_extended_result_codes(impl->db, 1);
  sqlite3_busy_timeout(impl->db, options.busy_timeout_ms);
  sqlite3* db = impl->db;
  const std::string& name = impl->name;
  Exec(db, name, "PRAGMA foreign_keys = ON");
  if (path != ":memory:") {
    Statement wal(db, name, "PRAGMA journal_mode = WAL");
    if (!wal.Step() || wal.Text(0) != "wal") {
      throw StoreError(name + ": cannot switch the database to WAL mode");
    }
  }
  // FULL: a committed frame survives power loss, not only a killed process.
  Exec(db, name, "PRAGMA synchronous = FULL");

  const int latest = LatestSchemaVersion();
  const int target = options.target_version > 0 ? options.target_version : latest;
  const int current = UserVersion(db, name);
  if (current > latest) {
    throw StoreError(name + ": database schema version " + std::to_string(current) +
                     " is newer than this TubeScope understands (" + std::to_string(latest) +
                     "); use a newer TubeScope");
  }
  for (const internal::Migration& m : internal::Migrations()) {
    if (m.version <= current || m.version > target) continue;
    impl->Transaction([&] {
      Exec(db, name, m.sql);
      Exec(db, name, ("PRAGMA user_version = " + std::to_string(m.version)).c_str());
    });
  }
  return std::unique_ptr<Store>(new Store(std::move(impl)));
}

StoreStatus Store::Inspect(const std::filesystem::path& path) {
  StoreStatus status;
  status.latest_schema_version = LatestSchemaVersion();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return status;
  status.exists = true;
  sqlite3* db = nullptr;
  const std::string name = path.string();
  if (sqlite3_open_v2(name.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close_v2(db);
    throw StoreError(name + ": cannot open database read-only: " + msg);
  }
  struct Closer {
    sqlite3* db;
    ~Closer() { sqlite3_close_v2(db); }
  } closer{db};
  sqlite3_busy_timeout(db, 5000);
  status.schema_version = UserVersion(db, name);
  {
    Statement st(db, name, "PRAGMA integrity_check");
    status.integrity = st.Step() ? st.Text(0) : "no answer";
  }
  auto count = [&](const char* sql) {
    Statement st(db, name, sql);
    return st.Step() ? static_cast<int>(st.Int(0)) : 0;
  };
  if (status.schema_version >= 1) {
    status.frames = CountFrameStatuses(db, name);
    status.runs = count("SELECT COUNT(*) FROM runs");
    status.measurements = count("SELECT COUNT(*) FROM measurements");
  }
  if (status.schema_version >= 2) status.calibrations = count("SELECT COUNT(*) FROM calibrations");
  return status;
}

const std::filesystem::path& Store::path() const { return impl_->path; }
int Store::SchemaVersion() const { return UserVersion(impl_->db, impl_->name); }

std::string Store::IntegrityCheck() const {
  Statement st(impl_->db, impl_->name, "PRAGMA integrity_check");
  std::string out;
  while (st.Step()) {
    if (!out.empty()) out += "; ";
    out += st.Text(0);
  }
  return out;
}

void Store::SetRecord(const std::string& root_path, const std::string& rig_sha256) {
  Statement st(impl_->db, impl_->name,
               "INSERT INTO record (id, root_path, rig_sha256, created_utc) VALUES (1, ?, ?, ?) "
               "ON CONFLICT(id) DO UPDATE SET root_path = excluded.root_path, "
               "rig_sha256 = excluded.rig_sha256");
  st.Bind(1, root_path).Bind(2, rig_sha256).Bind(3, NowUtc()).Run();
}

std::optional<std::string> Store::RecordRoot() const {
  Statement st(impl_->db, impl_->name, "SELECT root_path FROM record WHERE id = 1");
  if (!st.Step()) return std::nullopt;
  return st.Text(0);
}

std::int64_t Store::BeginRun(const RunInfo& info) {
  std::int64_t id = 0;
  const std::string host = HostName();
  impl_->Transaction([&] {
    {
      Statement stale(impl_->db, impl_->name,
                      "SELECT id, pid FROM runs WHERE status = 'running' AND host = ?");
      stale.Bind(1, host);
      std::vector<std::int64_t> dead;
      while (stale.Step()) {
        if (!ProcessAlive(static_cast<int>(stale.Int(1)))) dead.push_back(stale.Int(0));
      }
      for (std::int64_t run : dead) {
        Statement(impl_->db, impl_->name,
                  "UPDATE runs SET status = 'interrupted', finished_utc = ? WHERE id = ?")
            .Bind(1, NowUtc())
            .Bind(2, run)
            .Run();
      }
    }
    Statement st(impl_->db, impl_->name,
                 "INSERT INTO runs (command, software_version, options_json, started_utc, status, "
                 "pid, host) VALUES (?, ?, ?, ?, 'running', ?, ?)");
    st.Bind(1, info.command)
        .Bind(2, info.software_version)
        .Bind(3, info.options_json)
        .Bind(4, NowUtc())
        .Bind(5, static_cast<int>(getpid()))
        .Bind(6, host)
        .Run();
    id = sqlite3_last_insert_rowid(impl_->db);
  });
  return id;
}

void Store::FinishRun(std::int64_t run_id, RunStatus status) {
  Statement(impl_->db, impl_->name, "UPDATE runs SET status = ?, finished_utc = ? WHERE id = ?")
      .Bind(1, ToString(status))
      .Bind(2, NowUtc())
      .Bind(3, run_id)
      .Run();
}

std::vector<RunRow> Store::Runs() const {
  Statement st(impl_->db, impl_->name,
               "SELECT id, command, software_version, options_json, started_utc, "
               "COALESCE(finished_utc, ''), status, pid FROM runs ORDER BY id");
  std::vector<RunRow> out;
  while (st.Step()) {
    RunRow r;
    r.id = st.Int(0);
    r.info = RunInfo{st.Text(1), st.Text(2), st.Text(3)};
    r.started_utc = st.Text(4);
    r.finished_utc = st.Text(5);
    r.status = ParseRunStatus(st.Text(6));
    r.pid = static_cast<int>(st.Int(7));
    out.push_back(std::move(r));
  }
  return out;
}

void Store::AddTiming(std::int64_t run_id, std::optional<int> frame, const StageTiming& timing) {
  Statement(impl_->db, impl_->name,
            "INSERT INTO stage_timings (run_id, frame, stage, seconds) VALUES (?, ?, ?, ?)")
      .Bind(1, run_id)
      .Bind(2, frame)
      .Bind(3, timing.stage)
      .Bind(4, timing.seconds)
      .Run();
}

std::vector<StageTiming> Store::Timings(std::int64_t run_id, std::optional<int> frame) const {
  Statement st(impl_->db, impl_->name,
               frame ? "SELECT stage, seconds FROM stage_timings WHERE run_id = ? AND frame = ? "
                       "ORDER BY rowid"
                     : "SELECT stage, seconds FROM stage_timings WHERE run_id = ? AND frame IS "
                       "NULL ORDER BY rowid");
  st.Bind(1, run_id);
  if (frame) st.Bind(2, *frame);
  std::vector<StageTiming> out;
  while (st.Step()) out.push_back({st.Text(0), st.Real(1)});
  return out;
}

void Store::RegisterFrames(const std::vector<std::pair<int, double>>& frame_timestamps) {
  impl_->Transaction([&] {
    Statement st(impl_->db, impl_->name,
                 "INSERT INTO frames (frame, timestamp_s) VALUES (?, ?) "
                 "ON CONFLICT(frame) DO UPDATE SET timestamp_s = excluded.timestamp_s");
    for (const auto& [frame, t] : frame_timestamps) st.Bind(1, frame).Bind(2, t).Run();
  });
}

std::vector<FrameRow> Store::Frames() const {
  Statement st(impl_->db, impl_->name,
               "SELECT frame, timestamp_s, status, reason, run_id FROM frames ORDER BY frame");
  std::vector<FrameRow> out;
  while (st.Step()) out.push_back(ReadFrameRow(st));
  return out;
}

std::vector<int> Store::FramesWithStatus(FrameStatus status) const {
  Statement st(impl_->db, impl_->name, "SELECT frame FROM frames WHERE status = ? ORDER BY frame");
  st.Bind(1, ToString(status));
  std::vector<int> out;
  while (st.Step()) out.push_back(static_cast<int>(st.Int(0)));
  return out;
}

std::optional<FrameRow> Store::Frame(int frame) const {
  Statement st(impl_->db, impl_->name,
               "SELECT frame, timestamp_s, status, reason, run_id FROM frames WHERE frame = ?");
  st.Bind(1, frame);
  if (!st.Step()) return std::nullopt;
  return ReadFrameRow(st);
}

FrameCounts Store::CountFrames() const { return CountFrameStatuses(impl_->db, impl_->name); }

void Store::CommitFrame(const FrameResult& result) {
  sqlite3* db = impl_->db;
  const std::string& name = impl_->name;
  impl_->Transaction([&] {
    impl_->ClearFrameResults(result.frame);
    Statement m(db, name,
                "INSERT INTO measurements (frame, height_mm, diameter_mm, method, estimator, "
                "fit_residual_mm) VALUES (?, ?, ?, ?, ?, ?)");
    for (const Measurement& x : result.measurements) {
      m.Bind(1, result.frame)
          .Bind(2, x.height_mm)
          .Bind(3, x.diameter_mm)
          .Bind(4, ToString(x.method))
          .Bind(5, ToString(x.estimator))
          .Bind(6, x.fit_residual_mm)
          .Run();
    }
    // Statements on v2 tables are prepared only when needed (a v1 database has none).
    std::optional<Statement> artifacts;
    if (!result.artifacts.empty()) {
      artifacts.emplace(db, name,
                        "INSERT INTO artifacts (frame, kind, path, point_count, face_count) "
                        "VALUES (?, ?, ?, ?, ?)");
    }
    for (const Artifact& x : result.artifacts) {
      Statement& a = *artifacts;
      a.Bind(1, result.frame)
          .Bind(2, x.kind)
          .Bind(3, x.path)
          .Bind(4, x.point_count)
          .Bind(5, x.face_count)
          .Run();
    }
    if (result.stagger) {
      Statement(db, name,
                "INSERT INTO stagger (frame, px_mm, pz_mm, residual_mm, slices) "
                "VALUES (?, ?, ?, ?, ?)")
          .Bind(1, result.frame)
          .Bind(2, result.stagger->px_mm)
          .Bind(3, result.stagger->pz_mm)
          .Bind(4, result.stagger->residual_mm)
          .Bind(5, result.stagger->slices)
          .Run();
    }
    for (const CylinderRow& c : result.cylinders) {
      Statement(db, name,
                "INSERT INTO cylinders (frame, method, axis_x, axis_y, axis_z, origin_x, "
                "origin_y, origin_z, radius_mm, rms_mm, points) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
          .Bind(1, result.frame)
          .Bind(2, ToString(c.method))
          .Bind(3, c.axis[0])
          .Bind(4, c.axis[1])
          .Bind(5, c.axis[2])
          .Bind(6, c.origin[0])
          .Bind(7, c.origin[1])
          .Bind(8, c.origin[2])
          .Bind(9, c.radius_mm)
          .Bind(10, c.rms_mm)
          .Bind(11, c.points)
          .Run();
    }
    Statement t(db, name,
                "INSERT INTO stage_timings (run_id, frame, stage, seconds) VALUES (?, ?, ?, ?)");
    for (const StageTiming& x : result.timings) {
      t.Bind(1, result.run_id).Bind(2, result.frame).Bind(3, x.stage).Bind(4, x.seconds).Run();
    }
    impl_->SetFrameStatus(result.frame, FrameStatus::kDone, result.run_id, "");
  });
}

void Store::MarkFrameFailed(int frame, std::int64_t run_id, const std::string& reason) {
  impl_->Transaction([&] {
    impl_->ClearFrameResults(frame);
    impl_->SetFrameStatus(frame, FrameStatus::kFailed, run_id, reason);
  });
}

void Store::ResetFrame(int frame) {
  impl_->Transaction([&] {
    impl_->ClearFrameResults(frame);
    impl_->SetFrameStatus(frame, FrameStatus::kPending, std::nullopt, "");
  });
}

std::vector<Measurement> Store::Measurements(std::optional<int> frame) const {
  Statement st(impl_->db, impl_->name,
               frame ? "SELECT frame, height_mm, diameter_mm, method, estimator, fit_residual_mm "
                       "FROM measurements WHERE frame = ? ORDER BY frame, height_mm, method, "
                       "estimator"
                     : "SELECT frame, height_mm, diameter_mm, method, estimator, fit_residual_mm "
                       "FROM measurements ORDER BY frame, height_mm, method, estimator");
  if (frame) st.Bind(1, *frame);
  std::vector<Measurement> out;
  while (st.Step()) {
    Measurement m;
    m.frame = static_cast<int>(st.Int(0));
    m.height_mm = st.Real(1);
    m.diameter_mm = st.Real(2);
    m.method = st.Text(3) == "corrected" ? Method::kCorrected : Method::kUncorrected;
    m.estimator = st.Text(4) == "fit" ? Estimator::kFit : Estimator::kMesh;
    m.fit_residual_mm = st.OptReal(5);
    out.push_back(m);
  }
  return out;
}

std::vector<Artifact> Store::Artifacts(int frame) const {
  Statement st(impl_->db, impl_->name,
               "SELECT kind, path, point_count, face_count FROM artifacts WHERE frame = ? "
               "ORDER BY kind");
  st.Bind(1, frame);
  std::vector<Artifact> out;
  while (st.Step()) out.push_back({st.Text(0), st.Text(1), st.Int(2), st.Int(3)});
  return out;
}

std::optional<Stagger> Store::FrameStagger(int frame) const {
  Statement st(impl_->db, impl_->name,
               "SELECT px_mm, pz_mm, residual_mm, slices FROM stagger WHERE frame = ?");
  st.Bind(1, frame);
  if (!st.Step()) return std::nullopt;
  return Stagger{st.Real(0), st.Real(1), st.OptReal(2), static_cast<int>(st.Int(3))};
}

std::vector<CylinderRow> Store::Cylinders(int frame) const {
  Statement st(impl_->db, impl_->name,
               "SELECT method, axis_x, axis_y, axis_z, origin_x, origin_y, origin_z, radius_mm, "
               "rms_mm, points FROM cylinders WHERE frame = ? ORDER BY method");
  st.Bind(1, frame);
  std::vector<CylinderRow> out;
  while (st.Step()) {
    CylinderRow c;
    c.method = st.Text(0) == "corrected" ? Method::kCorrected : Method::kUncorrected;
    for (int k = 0; k < 3; ++k) {
      c.axis[k] = st.Real(1 + k);
      c.origin[k] = st.Real(4 + k);
    }
    c.radius_mm = st.Real(7);
    c.rms_mm = st.Real(8);
    c.points = st.Int(9);
    out.push_back(c);
  }
  return out;
}

std::int64_t Store::AddCalibration(const CalibrationRow& row) {
  Statement(impl_->db, impl_->name,
            "INSERT INTO calibrations (run_id, created_utc, yaml_path, inputs_json, quality_json, "
            "verdict) VALUES (?, ?, ?, ?, ?, ?)")
      .Bind(1, row.run_id)
      .Bind(2, row.created_utc.empty() ? NowUtc() : row.created_utc)
      .Bind(3, row.yaml_path)
      .Bind(4, row.inputs_json)
      .Bind(5, row.quality_json)
      .Bind(6, ToString(row.verdict))
      .Run();
  return sqlite3_last_insert_rowid(impl_->db);
}

std::optional<CalibrationRow> Store::LatestCalibration() const {
  Statement st(impl_->db, impl_->name,
               "SELECT id, run_id, created_utc, yaml_path, inputs_json, quality_json, verdict "
               "FROM calibrations ORDER BY id DESC LIMIT 1");
  if (!st.Step()) return std::nullopt;
  CalibrationRow r;
  r.id = st.Int(0);
  if (!st.IsNull(1)) r.run_id = st.Int(1);
  r.created_utc = st.Text(2);
  r.yaml_path = st.Text(3);
  r.inputs_json = st.Text(4);
  r.quality_json = st.Text(5);
  r.verdict = ParseVerdict(st.Text(6));
  return r;
}

std::optional<double> Store::AcquisitionClock() const {
  Statement st(impl_->db, impl_->name, "SELECT t0_unix_s FROM acquisition_clock WHERE id = 1");
  if (!st.Step()) return std::nullopt;
  return st.Real(0);
}

double Store::SetAcquisitionClockIfUnset(double t0_unix_s) {
  Statement(impl_->db, impl_->name,
            "INSERT OR IGNORE INTO acquisition_clock (id, t0_unix_s, t0_utc) VALUES (1, ?, ?)")
      .Bind(1, t0_unix_s)
      .Bind(2, NowUtc())
      .Run();
  return *AcquisitionClock();
}

void Store::RecordShot(const ShotRow& shot, double timestamp_s) {
  impl_->Transaction([&] {
    Statement(impl_->db, impl_->name,
              "INSERT OR IGNORE INTO frames (frame, timestamp_s) VALUES (?, ?)")
        .Bind(1, shot.frame)
        .Bind(2, timestamp_s)
        .Run();
    Statement(impl_->db, impl_->name,
              "INSERT OR REPLACE INTO shots (frame, run_id, cameras_expected, cameras_ok, "
              "missing, skew_ms, complete) VALUES (?, ?, ?, ?, ?, ?, ?)")
        .Bind(1, shot.frame)
        .Bind(2, shot.run_id)
        .Bind(3, shot.cameras_expected)
        .Bind(4, shot.cameras_ok)
        .Bind(5, shot.missing)
        .Bind(6, shot.skew_ms)
        .Bind(7, shot.complete() ? 1 : 0)
        .Run();
  });
}

std::vector<ShotRow> Store::Shots() const {
  Statement st(impl_->db, impl_->name,
               "SELECT frame, run_id, cameras_expected, cameras_ok, missing, skew_ms FROM shots "
               "ORDER BY frame");
  std::vector<ShotRow> out;
  while (st.Step()) {
    ShotRow r;
    r.frame = static_cast<int>(st.Int(0));
    if (!st.IsNull(1)) r.run_id = st.Int(1);
    r.cameras_expected = static_cast<int>(st.Int(2));
    r.cameras_ok = static_cast<int>(st.Int(3));
    r.missing = st.Text(4);
    r.skew_ms = st.OptReal(5);
    out.push_back(r);
  }
  return out;
}

void Store::SetCameraStats(std::int64_t run_id, const CameraStatsRow& c) {
  Statement(impl_->db, impl_->name,
            "INSERT OR REPLACE INTO camera_stats (run_id, camera, serial, shots_ok, failures, "
            "incomplete_buffers, reconnects, resent_packets, missing_packets, max_skew_ms, bytes, "
            "seconds, last_error) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
      .Bind(1, run_id)
      .Bind(2, c.camera)
      .Bind(3, c.serial)
      .Bind(4, c.shots_ok)
      .Bind(5, c.failures)
      .Bind(6, c.incomplete_buffers)
      .Bind(7, c.reconnects)
      .Bind(8, c.resent_packets)
      .Bind(9, c.missing_packets)
      .Bind(10, c.max_skew_ms)
      .Bind(11, c.bytes)
      .Bind(12, c.seconds)
      .Bind(13, c.last_error)
      .Run();
}

std::vector<CameraStatsRow> Store::CameraStats(std::int64_t run_id) const {
  Statement st(impl_->db, impl_->name,
               "SELECT camera, serial, shots_ok, failures, incomplete_buffers, reconnects, "
               "resent_packets, missing_packets, max_skew_ms, bytes, seconds, last_error FROM "
               "camera_stats WHERE run_id = ? ORDER BY camera");
  st.Bind(1, run_id);
  std::vector<CameraStatsRow> out;
  while (st.Step()) {
    CameraStatsRow c;
    c.camera = st.Text(0);
    c.serial = st.Text(1);
    c.shots_ok = st.Int(2);
    c.failures = st.Int(3);
    c.incomplete_buffers = st.Int(4);
    c.reconnects = st.Int(5);
    c.resent_packets = st.Int(6);
    c.missing_packets = st.Int(7);
    c.max_skew_ms = st.Real(8);
    c.bytes = st.Int(9);
    c.seconds = st.Real(10);
    c.last_error = st.Text(11);
    out.push_back(c);
  }
  return out;
}

}  // namespace tubescope
