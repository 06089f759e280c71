#include "core/database/database.h"

#include <sqlite3.h>

#include "core/database/database_schema.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

// The SQL of a failing step, on one line and short enough for a one-line error.
std::string OneLine(const char* sql) {
  std::string s = sql ? sql : "";
  for (char& c : s) {
    if (c == '\n') c = ' ';
  }
  if (s.size() > 120) s = s.substr(0, 117) + "...";
  return s;
}

[[noreturn]] void Throw(const std::string& name, const char* sql, const std::string& message) {
  throw StoreError(name + ": SQLite error '" + message + "' in: " + OneLine(sql));
}

// SQLite's message, with what it means for a record when the cause is common.
std::string Describe(sqlite3* db) {
  std::string msg = sqlite3_errmsg(db);
  switch (sqlite3_extended_errcode(db) & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      msg +=
          " (another process has held the database's write lock for longer than the busy "
          "timeout: is another tubescope writing to this record?)";
      break;
    case SQLITE_FULL:
      msg +=
          " (the disk is full: free space and run the command again; nothing committed is "
          "lost)";
      break;
    case SQLITE_IOERR:
      msg += " (the disk refused a write or read: full, removed or failing?)";
      break;
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      msg += " (the file is damaged or not a TubeScope database)";
      break;
    default:
      break;
  }
  return msg;
}

void ExecSql(sqlite3* db, const std::string& name, const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    sqlite3_free(err);
    Throw(name, sql, Describe(db));
  }
}

int UserVersion(sqlite3* db, const std::string& name) {
  Statement st(db, name, "PRAGMA user_version");
  return st.Step() ? static_cast<int>(st.Int(0)) : 0;
}

int CountRows(sqlite3* db, const std::string& name, const char* sql) {
  Statement st(db, name, sql);
  return st.Step() ? static_cast<int>(st.Int(0)) : 0;
}

}  // namespace

// ---- Statement ----------------------------------------------------------------------------

Statement::Statement(sqlite3* db, const std::string& db_name, const char* sql)
    : db_(db), name_(db_name) {
  if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
    Throw(name_, sql, Describe(db_));
  }
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), name_(std::move(other.name_)), stmt_(other.stmt_) {
  other.stmt_ = nullptr;
}

void Statement::Check(int rc) const {
  if (rc != SQLITE_OK) Fail();
}

void Statement::Fail() const { Throw(name_, sqlite3_sql(stmt_), Describe(db_)); }

void Statement::BindOne(int i, std::int64_t v) { Check(sqlite3_bind_int64(stmt_, i, v)); }
void Statement::BindOne(int i, double v) { Check(sqlite3_bind_double(stmt_, i, v)); }
void Statement::BindOne(int i, const std::string& v) {
  Check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
}
void Statement::BindOne(int i, std::nullopt_t) { Check(sqlite3_bind_null(stmt_, i)); }

bool Statement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  Fail();
}

void Statement::Run() {
  while (Step()) {
  }
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool Statement::IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
std::int64_t Statement::Int(int col) const { return sqlite3_column_int64(stmt_, col); }
double Statement::Real(int col) const { return sqlite3_column_double(stmt_, col); }
std::string Statement::Text(int col) const {
  const unsigned char* t = sqlite3_column_text(stmt_, col);
  return t ? reinterpret_cast<const char*>(t) : "";
}

// ---- Database -----------------------------------------------------------------------------

Database::Database(std::filesystem::path path, sqlite3* db)
    : path_(std::move(path)), name_(path_.string()), db_(db) {}

Database::~Database() {
  if (db_) sqlite3_close_v2(db_);
}

int Database::LatestSchemaVersion() { return internal::Migrations().back().version; }

std::unique_ptr<Database> Database::Open(const std::filesystem::path& path,
                                         const Options& options) {
  const std::string name = path.string();
  sqlite3* raw = nullptr;
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  if (sqlite3_open_v2(name.c_str(), &raw, flags, nullptr) != SQLITE_OK) {
    const std::string msg = raw ? sqlite3_errmsg(raw) : "out of memory";
    sqlite3_close_v2(raw);
    throw StoreError(name + ": cannot open database: " + msg);
  }
  std::unique_ptr<Database> db(new Database(path, raw));
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, options.busy_timeout_ms);
  db->Exec("PRAGMA foreign_keys = ON");
  if (path != ":memory:") {
    const std::string mode = options.wal ? "wal" : "delete";
    Statement journal =
        db->Prepare(options.wal ? "PRAGMA journal_mode = WAL" : "PRAGMA journal_mode = DELETE");
    if (!journal.Step() || journal.Text(0) != mode) {
      throw StoreError(name + ": cannot switch the database to journal mode " + mode);
    }
  }
  // FULL: a committed frame survives power loss, not only a killed process.
  db->Exec("PRAGMA synchronous = FULL");

  const int latest = LatestSchemaVersion();
  const int target = options.target_version > 0 ? options.target_version : latest;
  const int current = db->SchemaVersion();
  if (current > latest) {
    throw StoreError(name + ": database schema version " + std::to_string(current) +
                     " is newer than this TubeScope understands (" + std::to_string(latest) +
                     "); use a newer TubeScope");
  }
  for (const internal::Migration& m : internal::Migrations()) {
    if (m.version <= current || m.version > target) continue;
    db->Transaction([&] {
      db->Exec(m.sql);
      db->Exec(("PRAGMA user_version = " + std::to_string(m.version)).c_str());
    });
  }
  return db;
}

DatabaseStatus Database::Inspect(const std::filesystem::path& path) {
  DatabaseStatus status;
  status.latest_schema_version = LatestSchemaVersion();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return status;
  status.exists = true;
  sqlite3* db = nullptr;
  const std::string name = path.string();
  if (sqlite3_open_v2(name.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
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
  if (status.schema_version >= 1) {
    Statement st(db, name, "SELECT status, COUNT(*) FROM frames GROUP BY status");
    while (st.Step()) {
      const std::string s = st.Text(0);
      const int n = static_cast<int>(st.Int(1));
      if (s == "done") {
        status.frames.done += n;
      } else if (s == "failed") {
        status.frames.failed += n;
      } else {
        status.frames.pending += n;
      }
    }
    status.runs = CountRows(db, name, "SELECT COUNT(*) FROM runs");
    status.measurements = CountRows(db, name, "SELECT COUNT(*) FROM measurements");
    if (status.runs > 0) {
      Statement last(db, name, "SELECT software_version FROM runs ORDER BY id DESC LIMIT 1");
      if (last.Step()) status.written_by = last.Text(0);
    }
  }
  if (status.schema_version >= 2) {
    status.calibrations = CountRows(db, name, "SELECT COUNT(*) FROM calibrations");
  }
  if (status.schema_version >= 6) {
    status.retry_failures =
        CountRows(db, name, "SELECT COUNT(*) FROM frames WHERE retry_failure != ''");
  }
  return status;
}

int Database::SchemaVersion() const { return UserVersion(db_, name_); }

std::string Database::IntegrityCheck() const {
  Statement st = Prepare("PRAGMA integrity_check");
  std::string out;
  while (st.Step()) {
    if (!out.empty()) out += "; ";
    out += st.Text(0);
  }
  return out;
}

std::int64_t Database::LastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }
int Database::Changes() const { return sqlite3_changes(db_); }

void Database::Exec(const char* sql) const { ExecSql(db_, name_, sql); }

void Database::Begin() {
  if (depth_++ == 0) {
    doomed_ = false;
    Exec("BEGIN IMMEDIATE");
  }
}

void Database::Commit() {
  if (--depth_ > 0) return;
  if (doomed_) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw StoreError(name_ + ": transaction rolled back: a nested step failed");
  }
  try {
    Exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void Database::Rollback() {
  if (--depth_ > 0) {
    doomed_ = true;
    return;
  }
  sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

}  // namespace tubescope
