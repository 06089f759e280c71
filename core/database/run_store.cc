#include "core/database/run_store.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <ctime>

#include "core/util/error.h"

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

std::string NowUtc() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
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

std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

bool ProcessAlive(int pid) { return pid > 0 && (kill(pid, 0) == 0 || errno == EPERM); }

constexpr const char* kFrameColumns =
    "SELECT frame, timestamp_s, status, reason, run_id, calibration_id, retry_failure, "
    "retry_failure_run_id FROM frames";

FrameRow ReadFrame(const Statement& st) {
  FrameRow r;
  std::string status;
  st.Read(r.frame, r.timestamp_s, status, r.reason, r.run_id, r.calibration_id, r.retry_failure,
          r.retry_failure_run_id);
  r.status = ParseFrameStatus(status);
  return r;
}

constexpr const char* kRunColumns =
    "SELECT id, command, software_version, options_json, started_utc, COALESCE(finished_utc, ''), "
    "status, pid FROM runs";

RunRow ReadRun(const Statement& st) {
  RunRow r;
  std::string status;
  st.Read(r.id, r.info.command, r.info.software_version, r.info.options_json, r.started_utc,
          r.finished_utc, status, r.pid);
  r.status = ParseRunStatus(status);
  return r;
}

}  // namespace

void RunStore::SetRecord(const std::string& root_path, const std::string& rig_sha256) {
  db_.Execute(
      "INSERT INTO record (id, root_path, rig_sha256, created_utc) VALUES (1, ?, ?, ?) "
      "ON CONFLICT(id) DO UPDATE SET root_path = excluded.root_path, "
      "rig_sha256 = excluded.rig_sha256",
      root_path, rig_sha256, NowUtc());
}

std::optional<std::string> RunStore::RecordRoot() const {
  Statement st = db_.Prepare("SELECT root_path FROM record WHERE id = 1");
  if (!st.Step()) return std::nullopt;
  return st.Text(0);
}

std::int64_t RunStore::BeginRun(const RunInfo& info) {
  std::int64_t id = 0;
  const std::string host = HostName();
  db_.Transaction([&] {
    std::vector<std::int64_t> dead;
    {
      Statement stale =
          db_.Prepare("SELECT id, pid FROM runs WHERE status = 'running' AND host = ?");
      stale.Bind(host);
      while (stale.Step()) {
        if (!ProcessAlive(static_cast<int>(stale.Int(1)))) dead.push_back(stale.Int(0));
      }
    }
    for (std::int64_t run : dead) {
      db_.Execute("UPDATE runs SET status = 'interrupted', finished_utc = ? WHERE id = ?", NowUtc(),
                  run);
    }
    db_.Execute(
        "INSERT INTO runs (command, software_version, options_json, started_utc, status, pid, "
        "host) VALUES (?, ?, ?, ?, 'running', ?, ?)",
        info.command, info.software_version, info.options_json, NowUtc(),
        static_cast<int>(getpid()), host);
    id = db_.LastInsertRowId();
  });
  return id;
}

void RunStore::FinishRun(std::int64_t run_id, RunStatus status) {
  db_.Execute("UPDATE runs SET status = ?, finished_utc = ? WHERE id = ?", ToString(status),
              NowUtc(), run_id);
}

std::vector<RunRow> RunStore::Runs() const {
  Statement st = db_.Prepare((std::string(kRunColumns) + " ORDER BY id").c_str());
  std::vector<RunRow> out;
  while (st.Step()) out.push_back(ReadRun(st));
  return out;
}

std::optional<RunRow> RunStore::Run(std::int64_t run_id) const {
  Statement st = db_.Prepare((std::string(kRunColumns) + " WHERE id = ?").c_str());
  st.Bind(run_id);
  if (!st.Step()) return std::nullopt;
  return ReadRun(st);
}

void RunStore::RegisterFrames(const std::vector<std::pair<int, double>>& frame_timestamps) {
  db_.Transaction([&] {
    Statement st = db_.Prepare(
        "INSERT INTO frames (frame, timestamp_s) VALUES (?, ?) "
        "ON CONFLICT(frame) DO UPDATE SET timestamp_s = excluded.timestamp_s");
    for (const auto& [frame, t] : frame_timestamps) st.Bind(frame, t).Run();
  });
}

void RunStore::RegisterFrame(int frame, double timestamp_s) {
  db_.Execute("INSERT OR IGNORE INTO frames (frame, timestamp_s) VALUES (?, ?)", frame,
              timestamp_s);
}

std::vector<FrameRow> RunStore::Frames() const {
  Statement st = db_.Prepare((std::string(kFrameColumns) + " ORDER BY frame").c_str());
  std::vector<FrameRow> out;
  while (st.Step()) out.push_back(ReadFrame(st));
  return out;
}

std::vector<int> RunStore::FramesWithStatus(FrameStatus status) const {
  Statement st = db_.Prepare("SELECT frame FROM frames WHERE status = ? ORDER BY frame");
  st.Bind(ToString(status));
  std::vector<int> out;
  while (st.Step()) out.push_back(static_cast<int>(st.Int(0)));
  return out;
}

std::optional<FrameRow> RunStore::Frame(int frame) const {
  Statement st = db_.Prepare((std::string(kFrameColumns) + " WHERE frame = ?").c_str());
  st.Bind(frame);
  if (!st.Step()) return std::nullopt;
  return ReadFrame(st);
}

FrameCounts RunStore::CountFrames() const {
  FrameCounts c;
  Statement st = db_.Prepare("SELECT status, COUNT(*) FROM frames GROUP BY status");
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

void RunStore::SetFrameStatus(int frame, FrameStatus status, std::optional<std::int64_t> run_id,
                              const std::string& reason,
                              std::optional<std::int64_t> calibration_id) {
  // A new state clears any earlier failed retry: it is about the result it replaces.
  db_.Execute(
      "UPDATE frames SET status = ?, reason = ?, run_id = ?, calibration_id = ?, "
      "updated_utc = ?, retry_failure = '', retry_failure_run_id = NULL, retry_failure_utc = NULL "
      "WHERE frame = ?",
      ToString(status), reason, run_id, calibration_id, NowUtc(), frame);
  if (db_.Changes() != 1) {
    throw StoreError(db_.name() + ": frame " + std::to_string(frame) +
                     " is not registered (RegisterFrames first)");
  }
}

void RunStore::SetRetryFailure(int frame, std::int64_t run_id, const std::string& reason) {
  db_.Execute(
      "UPDATE frames SET retry_failure = ?, retry_failure_run_id = ?, retry_failure_utc = ? "
      "WHERE frame = ?",
      reason, run_id, NowUtc(), frame);
  if (db_.Changes() != 1) {
    throw StoreError(db_.name() + ": frame " + std::to_string(frame) + " is not registered");
  }
}

}  // namespace tubescope
