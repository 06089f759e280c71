#include "acquisition/live/shot_recorder.h"

#include <sys/resource.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <fmt/core.h>

#include "core/database/event_store.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "core/util/atomic_file.h"
#include "core/util/log.h"
#include "core/util/options_json.h"
#include "core/util/version.h"

namespace tubescope {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One rig camera: its source while up, the reopen attempt in flight while down.
struct Slot {
  Camera camera;
  std::unique_ptr<CameraSource> source;
  std::future<std::unique_ptr<CameraSource>> reopening;
  Clock::time_point retry_at{};
  double backoff_s = 0.;
  int consecutive_misses = 0;
  CameraStatsRow stats;
  CameraCounters counted;  // counters of sources already closed
  Clock::time_point up_since{};
  bool up() const { return source != nullptr; }
};

void Accumulate(Slot& s) {
  if (!s.source) return;
  const CameraCounters c = s.source->counters();
  s.stats.resent_packets = static_cast<std::int64_t>(s.counted.resent_packets + c.resent_packets);
  s.stats.missing_packets =
      static_cast<std::int64_t>(s.counted.missing_packets + c.missing_packets);
  s.stats.bytes = static_cast<std::int64_t>(s.counted.bytes + c.bytes);
}

void TakeDown(Slot& s, const std::string& why, const RecorderOptions& o) {
  if (!s.source) return;
  Accumulate(s);
  const CameraCounters c = s.source->counters();
  s.counted.resent_packets += c.resent_packets;
  s.counted.missing_packets += c.missing_packets;
  s.counted.bytes += c.bytes;
  s.stats.seconds += Seconds(Clock::now() - s.up_since);
  s.source.reset();
  s.stats.last_error = why;
  s.backoff_s = o.reconnect_first_s;
  s.retry_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(s.backoff_s));
  log::Warn("camera {}: {}; reconnecting in the background", s.camera.id, why);
}

// A camera drop, reconnect or start-up failure in the record's event log
// (core/database/event_store.h).
void CameraEvent(EventStore& events, std::int64_t run_id, int frame, const std::string& camera,
                 const std::string& what) {
  events.Add({EventKind::kCamera, frame, "", "camera " + camera + ": " + what, run_id});
}

}  // namespace

CameraFactory AravisCameraFactory() {
  // One discovery for the start-up of all cameras; a reconnect (serial not found, or an
  // address that no longer answers) discovers again.
  struct Cache {
    std::mutex mutex;
    std::optional<std::vector<CameraInfo>> known;
  };
  auto cache = std::make_shared<Cache>();
  return [cache](const Camera& c) {
    std::vector<CameraInfo> known;
    {
      std::lock_guard<std::mutex> lock(cache->mutex);
      if (!cache->known) cache->known = ListCameras();
      known = *cache->known;
      cache->known.reset();  // used once per camera: later opens rediscover
      for (const CameraInfo& k : known) {
        if (k.serial != c.serial) {
          if (!cache->known) cache->known.emplace();
          cache->known->push_back(k);
        }
      }
    }
    return OpenCamera(c.id, c.serial, known);
  };
}

void PrepareRecordForAcquisition(const fs::path& dir, const fs::path& rig_yaml) {
  std::error_code ec;
  if (!fs::is_regular_file(rig_yaml, ec)) {
    throw Error(rig_yaml.string() + ": no such rig description (expected rig.yaml)");
  }
  Rig::Load(rig_yaml);  // validates, throws InputError naming the key
  const std::string rig_text = ReadAll(rig_yaml);
  if (fs::exists(dir, ec)) {
    const fs::path existing = dir / "rig.yaml";
    if (!fs::is_regular_file(existing, ec)) {
      throw Error(dir.string() +
                  ": exists and is not a test record (no rig.yaml); choose a new "
                  "folder or an existing record to continue");
    }
    if (ReadAll(existing) != rig_text) {
      throw Error(dir.string() + ": is a record with another rig.yaml than " + rig_yaml.string() +
                  "; continuing it would mix rigs (use a new folder)");
    }
    fs::create_directories(dir / "frames");
    return;
  }
  fs::create_directories(dir / "frames");
  fs::create_directories(dir / "calibration");
  WriteTextAtomically(dir / "rig.yaml", rig_text);
}

void RecorderOptions::Check() const {
  options::ExpectNonNegative("interval_s", interval_s);
  options::ExpectNonNegative("count", count);
  options::ExpectInRange("timeouts_before_reconnect", timeouts_before_reconnect, 1, 1000);
  options::ExpectPositive("reconnect_first_s", reconnect_first_s);
  options::Expect(reconnect_max_s >= reconnect_first_s && std::isfinite(reconnect_max_s),
                  "reconnect_max_s", reconnect_max_s, "a number >= reconnect_first_s");
  options::ExpectNonNegative("startup_retry_s", startup_retry_s);
}

namespace {

// Clock::duration of `seconds`.
Clock::duration Duration(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// The index text to rewrite after every shot: the header, then the record's rows as they are.
std::string IndexText(const TestRecord& record) {
  std::string index = "frame,timestamp_s,cameras,complete\n";
  std::ifstream in(record.index_csv());
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      header = false;
      if (line.rfind("frame,timestamp_s", 0) == 0) continue;
    }
    if (!line.empty()) index += line + "\n";
  }
  return index;
}

// A source opened and started, retried for `retry_s` while opening fails (a camera whose control
// is still held, e.g. by a killed acquisition, until its heartbeat times out).
std::unique_ptr<CameraSource> StartCamera(const CameraFactory& factory, const Acquisition& acq,
                                          const Camera& cam, double retry_s) {
  const auto until = Clock::now() + Duration(retry_s);
  for (;;) {
    try {
      auto src = factory(cam);
      src->Start(acq);
      return src;
    } catch (const std::exception&) {
      if (Clock::now() >= until) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
  }
}

// One run of RecordShots: the record, its stores, the cameras' slots and the run's tally.
class ShotSession {
 public:
  ShotSession(const fs::path& record_dir, const CameraFactory& factory, const RecorderOptions& o)
      : record_(TestRecord::Open(record_dir)),
        acq_(record_.rig().acquisition),
        o_(o),
        factory_(factory),
        interval_(o.interval_s > 0. ? o.interval_s : acq_.interval_s) {}

  void Begin();
  void OpenCameras();
  ShotResult TakeShot(Clock::time_point tick, bool first);
  void Finish(Clock::time_point start, double cpu0, bool stopped);
  double interval() const { return interval_; }
  const RecorderSummary& summary() const { return summary_; }

 private:
  void ReopenCameras();
  std::vector<Grab> TriggerAndGrab(ShotResult& report);
  std::vector<std::uint64_t> WriteImages(const std::vector<Grab>& got, ShotResult& report);
  void IndexShot(const ShotResult& report, const std::vector<std::uint64_t>& stamps);
  void UpdateCameraStats(const std::vector<Grab>& got, const std::vector<std::uint64_t>& stamps,
                         ShotResult& report);

  TestRecord record_;
  const Acquisition& acq_;
  const RecorderOptions& o_;
  const CameraFactory& factory_;
  double interval_;
  std::unique_ptr<Database> db_;
  std::optional<RunStore> runs_;
  std::optional<ShotStore> shots_;
  std::optional<EventStore> events_;
  RecorderSummary summary_;
  std::string index_;
  int frame_ = 0;
  double t0_ = 0.;
  std::vector<Slot> slots_;
  std::vector<double> start_delays_;
};

// The run (with the options in force and the rig's trigger and pixel format), the index to
// resume after its last shot, the acquisition clock and one slot per rig camera.
void ShotSession::Begin() {
  record_.PrepareResults();
  db_ = Database::Open(record_.database_path());
  runs_.emplace(*db_);
  shots_.emplace(*db_);
  events_.emplace(*db_);
  RecorderOptions effective = o_;
  effective.interval_s = interval_;
  nlohmann::json run_options = options::ToJsonValue(effective);
  run_options["trigger"] = acq_.trigger;  // the rig's settings in force (rig.yaml)
  run_options["pixel_format"] = acq_.pixel_format;
  summary_.run_id = runs_->BeginRun({"acquire", SoftwareVersion(), run_options.dump()});
  // Resume after the last indexed shot; index rows are kept as they are.
  const std::vector<FrameEntry> existing = record_.Frames();
  index_ = IndexText(record_);
  frame_ = existing.empty() ? 0 : existing.back().frame + 1;
  summary_.first_frame = frame_;
  t0_ = shots_->SetAcquisitionClockIfUnset(UnixNow());
  for (const Camera& c : record_.rig().cameras) {
    Slot s;
    s.camera = c;
    s.stats.camera = c.id;
    s.stats.serial = c.serial;
    slots_.push_back(std::move(s));
  }
}

// Opens all cameras in parallel (discovery takes a while per camera), each retried for
// startup_retry_s; one that cannot be started is an event and is retried during the run.
// Throws CameraError (the run marked failed) when none starts.
void ShotSession::OpenCameras() {
  std::vector<std::future<std::unique_ptr<CameraSource>>> opening;
  for (Slot& s : slots_) {
    opening.push_back(std::async(std::launch::async, [this, cam = s.camera] {
      return StartCamera(factory_, acq_, cam, o_.startup_retry_s);
    }));
  }
  int up = 0;
  std::string errors;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    try {
      slots_[i].source = opening[i].get();
      slots_[i].up_since = Clock::now();
      ++up;
    } catch (const std::exception& e) {
      errors += std::string("\n  ") + e.what();
      slots_[i].stats.last_error = e.what();
      slots_[i].backoff_s = o_.reconnect_first_s;
      slots_[i].retry_at = Clock::now();
      log::Warn("{}", e.what());
      CameraEvent(*events_, summary_.run_id, frame_, slots_[i].camera.id,
                  std::string("not started: ") + e.what());
    }
  }
  if (up == 0) {
    runs_->FinishRun(summary_.run_id, RunStatus::kFailed);
    throw CameraError("all", "", "no camera of the rig could be started:" + errors);
  }
}

// Cameras coming back: reopen attempts in the background (with back-off), swapped in when
// ready, so a shot never waits for one.
void ShotSession::ReopenCameras() {
  for (Slot& s : slots_) {
    if (s.up()) continue;
    if (s.reopening.valid()) {
      if (s.reopening.wait_for(std::chrono::seconds(0)) != std::future_status::ready) continue;
      try {
        s.source = s.reopening.get();
        s.up_since = Clock::now();
        ++s.stats.reconnects;
        s.consecutive_misses = 0;
        log::Info("camera {}: reconnected", s.camera.id);
        CameraEvent(*events_, summary_.run_id, frame_, s.camera.id, "reconnected");
      } catch (const std::exception& e) {
        s.stats.last_error = e.what();
        s.backoff_s =
            std::min(o_.reconnect_max_s, std::max(o_.reconnect_first_s, 2. * s.backoff_s));
        s.retry_at = Clock::now() + Duration(s.backoff_s);
      }
    } else if (Clock::now() >= s.retry_at) {
      s.reopening = std::async(std::launch::async, [this, cam = s.camera] {
        auto src = factory_(cam);
        src->Start(acq_);
        return src;
      });
    }
  }
}

// Triggers every camera that is up and collects one buffer from each (in parallel, each with
// the rig's timeout); a slot that is down gets an empty Grab.
std::vector<Grab> ShotSession::TriggerAndGrab(ShotResult& report) {
  report.triggered_at = Clock::now();
  for (Slot& s : slots_) {
    if (!s.up()) continue;
    try {
      s.source->Trigger();
    } catch (const std::exception& e) {
      s.stats.last_error = e.what();
    }
  }
  std::vector<std::future<Grab>> grabs(slots_.size());
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    if (!slots_[i].up()) continue;
    grabs[i] = std::async(std::launch::async, [src = slots_[i].source.get(), t = acq_.timeout_s] {
      return src->Next(t);
    });
  }
  std::vector<Grab> got(slots_.size());
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    if (grabs[i].valid()) got[i] = grabs[i].get();
  }
  return got;
}

// A slot's failed grab: counted, and a lost camera (or one that timed out too often in a row)
// taken down for reconnecting.
void CountFailedGrab(Slot& s, const Grab& g, int frame, const RecorderOptions& o,
                     EventStore& events, std::int64_t run_id) {
  ++s.stats.failures;
  if (g.status == GrabStatus::kIncomplete) ++s.stats.incomplete_buffers;
  s.stats.last_error = fmt::format("frame {}: {}: {}", frame, ToString(g.status), g.message);
  if (g.status == GrabStatus::kLost ||
      (g.status == GrabStatus::kTimeout && ++s.consecutive_misses >= o.timeouts_before_reconnect)) {
    TakeDown(s, s.stats.last_error, o);
    CameraEvent(events, run_id, frame, s.camera.id,
                "lost (" + s.stats.last_error + "), reconnecting");
  }
}

// Writes the images that arrived (in parallel, each atomically); returns their host
// timestamps. A write that fails loses data: the run is marked failed and Error names the
// frame and camera.
std::vector<std::uint64_t> ShotSession::WriteImages(const std::vector<Grab>& got,
                                                    ShotResult& report) {
  std::vector<std::future<void>> writes;
  std::vector<std::string> write_errors(slots_.size());
  std::vector<std::uint64_t> stamps;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    Slot& s = slots_[i];
    if (!s.up() || got[i].status != GrabStatus::kOk) {
      report.missing.push_back(s.camera.id);
      if (!s.up()) {
        ++s.stats.failures;
      } else {
        CountFailedGrab(s, got[i], frame_, o_, *events_, summary_.run_id);
      }
      continue;
    }
    s.consecutive_misses = 0;
    stamps.push_back(got[i].host_timestamp_ns);
    const fs::path file = record_.frame_image(frame_, s.camera.id);
    writes.push_back(std::async(std::launch::async, [&, i, file] {
      try {
        fs::create_directories(file.parent_path());
        WriteAtomically(file, [&](const fs::path& tmp) {
          if (!cv::imwrite(tmp.string(), got[i].image)) {
            throw Error(file.string() + ": cannot write PNG");
          }
        });
      } catch (const std::exception& e) {
        write_errors[i] = e.what();
      }
    }));
  }
  for (auto& w : writes) w.get();
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    if (write_errors[i].empty()) continue;
    runs_->FinishRun(summary_.run_id, RunStatus::kFailed);
    throw Error("frame " + std::to_string(frame_) + ", camera " + slots_[i].camera.id + ": " +
                write_errors[i]);
  }
  return stamps;
}

// A shot with at least one image: its index row (the index rewritten atomically) and its row in
// the store; the next shot gets the next frame number. A shot without images writes nothing.
void ShotSession::IndexShot(const ShotResult& report, const std::vector<std::uint64_t>& stamps) {
  std::string missing;
  for (const std::string& m : report.missing) missing += (missing.empty() ? "" : ",") + m;
  if (report.cameras_ok == 0) {
    log::Warn("shot at t = {:.1f} s: no camera delivered an image; nothing written",
              report.timestamp_s);
    return;
  }
  index_ += fmt::format("{},{:.3f},{},{}\n", frame_, report.timestamp_s, report.cameras_ok,
                        report.missing.empty() ? 1 : 0);
  WriteTextAtomically(record_.index_csv(), index_);
  ShotRow row;
  row.frame = frame_;
  row.run_id = summary_.run_id;
  row.cameras_expected = report.cameras_expected;
  row.cameras_ok = report.cameras_ok;
  row.missing = missing;
  if (!stamps.empty()) row.skew_ms = report.skew_ms;
  shots_->RecordShot(row, report.timestamp_s);
  ++summary_.shots;
  report.missing.empty() ? ++summary_.complete : ++summary_.incomplete;
  ++frame_;
}

// Each camera's statistics after a shot (stored), its health and image in the report.
void ShotSession::UpdateCameraStats(const std::vector<Grab>& got,
                                    const std::vector<std::uint64_t>& stamps, ShotResult& report) {
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    Slot& s = slots_[i];
    if (got[i].status == GrabStatus::kOk && s.up()) {
      ++s.stats.shots_ok;
      s.stats.max_skew_ms = std::max(
          s.stats.max_skew_ms,
          stamps.empty()
              ? 0.
              : std::abs(static_cast<double>(got[i].host_timestamp_ns) -
                         static_cast<double>(*std::min_element(stamps.begin(), stamps.end()))) /
                    1e6);
    }
    Accumulate(s);
    CameraStatsRow row = s.stats;
    if (s.up()) row.seconds += Seconds(Clock::now() - s.up_since);
    shots_->SetCameraStats(summary_.run_id, row);
    report.cameras.push_back({s.camera.id, s.up(), row});
    if (got[i].status == GrabStatus::kOk) report.images[s.camera.id] = got[i].image;
  }
}

// One shot at its scheduled `tick` (`first`: the first of the run, never late).
ShotResult ShotSession::TakeShot(Clock::time_point tick, bool first) {
  ShotResult report;
  report.late = Clock::now() - tick > std::chrono::milliseconds(200) && !first;
  ReopenCameras();
  const double timestamp_s = UnixNow() - t0_;
  const std::vector<Grab> got = TriggerAndGrab(report);
  report.start_delay_ms =
      std::chrono::duration<double, std::milli>(report.triggered_at - tick).count();
  start_delays_.push_back(report.start_delay_ms);
  const std::vector<std::uint64_t> stamps = WriteImages(got, report);
  if (!stamps.empty()) {
    const auto [lo, hi] = std::minmax_element(stamps.begin(), stamps.end());
    report.skew_ms = static_cast<double>(*hi - *lo) / 1e6;
  }
  report.skew_exceeded = report.skew_ms > acq_.skew_tolerance_ms;
  report.frame = frame_;
  report.timestamp_s = timestamp_s;
  report.cameras_expected = static_cast<int>(slots_.size());
  report.cameras_ok = report.cameras_expected - static_cast<int>(report.missing.size());
  IndexShot(report, stamps);
  summary_.late += report.late;
  summary_.skew_exceeded += report.skew_exceeded;
  UpdateCameraStats(got, stamps, report);
  return report;
}

// The cameras stopped and their final statistics stored, the reopen attempts in flight waited
// for, the run's times and start delays, the run finished (interrupted when stopped).
void ShotSession::Finish(Clock::time_point start, double cpu0, bool stopped) {
  for (Slot& s : slots_) {
    Accumulate(s);
    if (s.up()) s.stats.seconds += Seconds(Clock::now() - s.up_since);
    if (s.source) s.source->Stop();
    shots_->SetCameraStats(summary_.run_id, s.stats);
    summary_.cameras.push_back(s.stats);
  }
  for (Slot& s : slots_) {
    if (s.reopening.valid()) {
      try {
        s.reopening.get();
      } catch (const std::exception&) {
      }
    }
  }
  summary_.seconds = Seconds(Clock::now() - start);
  summary_.cpu_seconds = CpuSeconds() - cpu0;
  if (!start_delays_.empty()) {
    std::sort(start_delays_.begin(), start_delays_.end());
    const auto at = [&](double q) {
      return start_delays_[static_cast<std::size_t>(
          q * static_cast<double>(start_delays_.size() - 1) + 0.5)];
    };
    summary_.start_delay_median_ms = at(0.5);
    summary_.start_delay_p99_ms = at(0.99);
    summary_.start_delay_max_ms = start_delays_.back();
  }
  runs_->FinishRun(summary_.run_id, stopped ? RunStatus::kInterrupted : RunStatus::kFinished);
}

}  // namespace

RecorderSummary RecordShots(const fs::path& record_dir, const CameraFactory& factory,
                            const RecorderOptions& o, const ShotCallback& on_shot, StopFlag stop) {
  o.Check();
  ShotSession session(record_dir, factory, o);
  session.Begin();
  session.OpenCameras();
  // Cameras drop a trigger that arrives while their acquisition is still starting.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const Clock::time_point start = Clock::now();
  const double cpu0 = CpuSeconds();
  Clock::time_point next = start;
  for (int shot = 0; (o.count == 0 || shot < o.count) && !stop.Requested(); ++shot) {
    // Wait for the tick (in small steps so a stop request is seen).
    while (Clock::now() < next && !stop.Requested()) {
      std::this_thread::sleep_for(
          std::min<Clock::duration>(next - Clock::now(), std::chrono::milliseconds(20)));
    }
    if (stop.Requested()) break;
    const ShotResult report = session.TakeShot(next, shot == 0);
    if (on_shot) on_shot(report);
    next += Duration(session.interval());
    if (next < Clock::now()) next = Clock::now();  // late: the next shot goes at once
  }
  session.Finish(start, cpu0, stop.Requested());
  return session.summary();
}

}  // namespace tubescope
