// The record's SQLite database (results/tubescope.db) behind our own interface: one
// connection, the schema's forward migrations (database_schema.cc, PRAGMA user_version), WAL
// journal, foreign keys on, synchronous FULL, and `Statement`, the one helper through which
// every domain store (core/database/run_store.h, calibration/calibration_store.h,
// analysis/results/result_store.h, acquisition/live/shot_store.h) binds its values and maps its
// rows. sqlite3.h stays inside database.cc. Schema: docs/database.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

struct sqlite3;
struct sqlite3_stmt;

namespace tubescope {

// A prepared statement. Bind(a, b, c) binds the values to ?1, ?2, ?3 in order (std::nullopt
// binds NULL); Step() returns true while a row is available; Read(x, y, z) reads columns 0,
// 1, 2 of the current row into the variables (NULL into an optional gives nullopt); Run()
// steps to the end and resets the statement for the next Bind. Errors throw StoreError naming
// the database and the SQL.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& db_name, const char* sql);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&&) = delete;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  template <typename... Values>
  Statement& Bind(const Values&... values) {
    [[maybe_unused]] int i = 0;
    (BindOne(++i, values), ...);
    return *this;
  }
  bool Step();
  void Run();

  template <typename... Fields>
  void Read(Fields&... fields) const {
    [[maybe_unused]] int col = 0;
    (ReadOne(col++, fields), ...);
  }
  bool IsNull(int col) const;
  std::int64_t Int(int col) const;
  double Real(int col) const;
  std::string Text(int col) const;

 private:
  void BindOne(int i, std::int64_t v);
  void BindOne(int i, int v) { BindOne(i, static_cast<std::int64_t>(v)); }
  void BindOne(int i, double v);
  void BindOne(int i, const std::string& v);
  void BindOne(int i, const char* v) { BindOne(i, std::string(v)); }
  void BindOne(int i, std::nullopt_t);
  template <typename T>
  void BindOne(int i, const std::optional<T>& v) {
    if (v) {
      BindOne(i, *v);
    } else {
      BindOne(i, std::nullopt);
    }
  }

  void ReadOne(int col, std::int64_t& v) const { v = Int(col); }
  void ReadOne(int col, int& v) const { v = static_cast<int>(Int(col)); }
  void ReadOne(int col, double& v) const { v = Real(col); }
  void ReadOne(int col, std::string& v) const { v = Text(col); }
  template <typename T>
  void ReadOne(int col, std::optional<T>& v) const {
    if (IsNull(col)) {
      v.reset();
    } else {
      T x{};
      ReadOne(col, x);
      v = x;
    }
  }

  void Check(int rc) const;
  [[noreturn]] void Fail() const;

  sqlite3* db_ = nullptr;
  std::string name_;
  sqlite3_stmt* stmt_ = nullptr;
};

// Frames by state (core/database/run_store.h has the frames themselves).
struct FrameCounts {
  int pending = 0, done = 0, failed = 0;
  int total() const { return pending + done + failed; }
};

// What a read-only look at a database finds (for `tubescope info` and `export`).
struct DatabaseStatus {
  bool exists = false;
  int schema_version = 0;
  int latest_schema_version = 0;
  std::string integrity;  // "ok" or SQLite's complaint
  FrameCounts frames;
  int runs = 0;
  int calibrations = 0;
  int measurements = 0;
  int retry_failures = 0;  // done frames whose later retry failed (their result kept; v6)
  // The TubeScope version of the latest run stored (empty: no run, or unreadable).
  std::string written_by;
  bool newer() const { return schema_version > latest_schema_version; }
};

class Database {
 public:
  struct Options {
    // Migrate no further than this version (tests of the migrations); 0 = latest.
    int target_version = 0;
    int busy_timeout_ms = 10000;
    // WAL (the default) lets readers see committed frames while a run writes; a file on a
    // network filesystem (a cluster task's shard, docs/cluster.md) takes SQLite's rollback
    // journal instead: WAL needs memory shared by every process that opens the file.
    bool wal = true;
  };

  // Opens or creates the database (":memory:" allowed) and migrates it forward.
  // Throws StoreError naming the file on failure, or if the file is newer than this build.
  static std::unique_ptr<Database> Open(const std::filesystem::path& path, const Options& options);
  static std::unique_ptr<Database> Open(const std::filesystem::path& path) {
    return Open(path, Options{});
  }
  // Read-only inspection, never creates or migrates anything.
  static DatabaseStatus Inspect(const std::filesystem::path& path);
  static int LatestSchemaVersion();

  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const std::string& name() const { return name_; }  // for messages
  int SchemaVersion() const;
  std::string IntegrityCheck() const;  // "ok" when healthy

  Statement Prepare(const char* sql) const { return Statement(db_, name_, sql); }
  // Prepares, binds and runs a statement that returns no rows.
  template <typename... Values>
  void Execute(const char* sql, const Values&... values) const {
    Prepare(sql).Bind(values...).Run();
  }
  std::int64_t LastInsertRowId() const;
  int Changes() const;  // rows changed by the last statement

  // BEGIN IMMEDIATE ... COMMIT around `body`, rolled back if it throws. Nested calls join the
  // outermost transaction (a domain store's transaction may call another store's writes); an
  // exception out of a nested body dooms the whole transaction, even if an outer body catches
  // it (the outermost commit then rolls back and throws).
  template <typename F>
  void Transaction(F&& body) {
    Begin();
    try {
      body();
    } catch (...) {
      Rollback();
      throw;
    }
    Commit();
  }

 private:
  Database(std::filesystem::path path, sqlite3* db);
  void Exec(const char* sql) const;
  void Begin();
  void Commit();
  void Rollback();

  std::filesystem::path path_;
  std::string name_;
  sqlite3* db_ = nullptr;
  int depth_ = 0;        // transaction nesting
  bool doomed_ = false;  // a nested body threw: roll back at the outermost level
};

}  // namespace tubescope
