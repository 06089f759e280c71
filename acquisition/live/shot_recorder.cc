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

#include "core/util/atomic_file.h"
#include "core/database/event_store.h"
#include "core/util/log.h"
#include "core/util/options_json.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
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

// A camera drop, reconnect or start-up failure in the record's event log (core/database/event_store.h).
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

RecorderSummary RecordShots(const fs::path& record_dir, const CameraFactory& factory,
                            const RecorderOptions& o, const ShotCallback& on_shot,
                            StopFlag stop) {
  o.Check();
  const TestRecord record = TestRecord::Open(record_dir);
  const Rig& rig = record.rig();
  const Acquisition& acq = rig.acquisition;
  const double interval = o.interval_s > 0. ? o.interval_s : acq.interval_s;
  record.PrepareResults();
  auto db = Database::Open(record.database_path());
  RunStore runs(*db);
  ShotStore shots(*db);
  EventStore events(*db);
  RecorderSummary summary;
  RecorderOptions effective = o;
  effective.interval_s = interval;
  nlohmann::json run_options = options::ToJsonValue(effective);
  run_options["trigger"] = acq.trigger;  // the rig's settings in force (rig.yaml)
  run_options["pixel_format"] = acq.pixel_format;
  summary.run_id = runs.BeginRun({"acquire", SoftwareVersion(), run_options.dump()});

  // Resume after the last indexed shot; index rows are kept as they are.
  std::vector<FrameEntry> existing = record.Frames();
  std::string index = "frame,timestamp_s,cameras,complete\n";
  {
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
  }
  int frame = existing.empty() ? 0 : existing.back().frame + 1;
  summary.first_frame = frame;
  const double t0 = shots.SetAcquisitionClockIfUnset(UnixNow());

  std::vector<Slot> slots;
  for (const Camera& c : rig.cameras) {
    Slot s;
    s.camera = c;
    s.stats.camera = c.id;
    s.stats.serial = c.serial;
    slots.push_back(std::move(s));
  }
  // Open all cameras (in parallel: discovery takes a while per camera). A camera whose
  // control is still held (e.g. by a killed acquisition, until its heartbeat times out) is
  // retried for `startup_retry_s`.
  {
    std::vector<std::future<std::unique_ptr<CameraSource>>> opening;
    for (Slot& s : slots) {
      opening.push_back(std::async(std::launch::async, [&factory, &acq, &o, cam = s.camera] {
        const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(o.startup_retry_s));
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
      }));
    }
    int up = 0;
    std::string errors;
    for (std::size_t i = 0; i < slots.size(); ++i) {
      try {
        slots[i].source = opening[i].get();
        slots[i].up_since = Clock::now();
        ++up;
      } catch (const std::exception& e) {
        errors += std::string("\n  ") + e.what();
        slots[i].stats.last_error = e.what();
        slots[i].backoff_s = o.reconnect_first_s;
        slots[i].retry_at = Clock::now();
        log::Warn("{}", e.what());
        CameraEvent(events, summary.run_id, frame, slots[i].camera.id,
                    std::string("not started: ") + e.what());
      }
    }
    if (up == 0) {
      runs.FinishRun(summary.run_id, RunStatus::kFailed);
      throw CameraError("all", "", "no camera of the rig could be started:" + errors);
    }
  }

  // Cameras drop a trigger that arrives while their acquisition is still starting.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const Clock::time_point start = Clock::now();
  const double cpu0 = CpuSeconds();
  Clock::time_point next = start;
  std::vector<double> start_delays;
  auto stopped = [&] { return stop.Requested(); };
  for (int shot = 0; (o.count == 0 || shot < o.count) && !stopped(); ++shot) {
    // Wait for the tick (in small steps so a stop request is seen).
    while (Clock::now() < next && !stopped()) {
      std::this_thread::sleep_for(
          std::min<Clock::duration>(next - Clock::now(), std::chrono::milliseconds(20)));
    }
    if (stopped()) break;
    ShotResult report;
    report.late = Clock::now() - next > std::chrono::milliseconds(200) && shot > 0;

    // Cameras coming back: reopen attempts in the background, swapped in when ready.
    for (Slot& s : slots) {
      if (s.up()) continue;
      if (s.reopening.valid()) {
        if (s.reopening.wait_for(std::chrono::seconds(0)) != std::future_status::ready) continue;
        try {
          s.source = s.reopening.get();
          s.up_since = Clock::now();
          ++s.stats.reconnects;
          s.consecutive_misses = 0;
          log::Info("camera {}: reconnected", s.camera.id);
          CameraEvent(events, summary.run_id, frame, s.camera.id, "reconnected");
        } catch (const std::exception& e) {
          s.stats.last_error = e.what();
          s.backoff_s =
              std::min(o.reconnect_max_s, std::max(o.reconnect_first_s, 2. * s.backoff_s));
          s.retry_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(s.backoff_s));
        }
      } else if (Clock::now() >= s.retry_at) {
        s.reopening = std::async(std::launch::async, [&factory, &acq, cam = s.camera] {
          auto src = factory(cam);
          src->Start(acq);
          return src;
        });
      }
    }

    const double timestamp_s = UnixNow() - t0;
    report.triggered_at = Clock::now();
    report.start_delay_ms =
        std::chrono::duration<double, std::milli>(report.triggered_at - next).count();
    start_delays.push_back(report.start_delay_ms);
    for (Slot& s : slots) {
      if (!s.up()) continue;
      try {
        s.source->Trigger();
      } catch (const std::exception& e) {
        s.stats.last_error = e.what();
      }
    }
    std::vector<std::future<Grab>> grabs(slots.size());
    for (std::size_t i = 0; i < slots.size(); ++i) {
      if (!slots[i].up()) continue;
      grabs[i] = std::async(std::launch::async, [src = slots[i].source.get(), t = acq.timeout_s] {
        return src->Next(t);
      });
    }
    std::vector<Grab> got(slots.size());
    for (std::size_t i = 0; i < slots.size(); ++i) {
      if (grabs[i].valid()) got[i] = grabs[i].get();
    }

    // Write the images that arrived (in parallel), atomically.
    std::vector<std::future<void>> writes;
    std::vector<std::string> write_errors(slots.size());
    std::vector<std::uint64_t> stamps;
    for (std::size_t i = 0; i < slots.size(); ++i) {
      Slot& s = slots[i];
      if (!s.up()) {
        report.missing.push_back(s.camera.id);
        ++s.stats.failures;
        continue;
      }
      const Grab& g = got[i];
      if (g.status != GrabStatus::kOk) {
        report.missing.push_back(s.camera.id);
        ++s.stats.failures;
        if (g.status == GrabStatus::kIncomplete) ++s.stats.incomplete_buffers;
        s.stats.last_error = fmt::format("frame {}: {}: {}", frame, ToString(g.status), g.message);
        if (g.status == GrabStatus::kLost ||
            (g.status == GrabStatus::kTimeout &&
             ++s.consecutive_misses >= o.timeouts_before_reconnect)) {
          TakeDown(s, s.stats.last_error, o);
          CameraEvent(events, summary.run_id, frame, s.camera.id,
                      "lost (" + s.stats.last_error + "), reconnecting");
        }
        continue;
      }
      s.consecutive_misses = 0;
      stamps.push_back(g.host_timestamp_ns);
      const fs::path file = record.frame_image(frame, s.camera.id);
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
    for (std::size_t i = 0; i < slots.size(); ++i) {
      if (write_errors[i].empty()) continue;
      // A disk problem loses data: stop rather than carry on silently.
      runs.FinishRun(summary.run_id, RunStatus::kFailed);
      throw Error("frame " + std::to_string(frame) + ", camera " + slots[i].camera.id + ": " +
                  write_errors[i]);
    }
    if (!stamps.empty()) {
      const auto [lo, hi] = std::minmax_element(stamps.begin(), stamps.end());
      report.skew_ms = static_cast<double>(*hi - *lo) / 1e6;
    }
    report.skew_exceeded = report.skew_ms > acq.skew_tolerance_ms;
    report.frame = frame;
    report.timestamp_s = timestamp_s;
    report.cameras_expected = static_cast<int>(slots.size());
    report.cameras_ok = report.cameras_expected - static_cast<int>(report.missing.size());

    std::string missing;
    for (const std::string& m : report.missing) missing += (missing.empty() ? "" : ",") + m;
    if (report.cameras_ok > 0) {
      index += fmt::format("{},{:.3f},{},{}\n", frame, timestamp_s, report.cameras_ok,
                           report.missing.empty() ? 1 : 0);
      WriteTextAtomically(record.index_csv(), index);
      ShotRow row;
      row.frame = frame;
      row.run_id = summary.run_id;
      row.cameras_expected = report.cameras_expected;
      row.cameras_ok = report.cameras_ok;
      row.missing = missing;
      if (!stamps.empty()) row.skew_ms = report.skew_ms;
      shots.RecordShot(row, timestamp_s);
      ++summary.shots;
      report.missing.empty() ? ++summary.complete : ++summary.incomplete;
      ++frame;
    } else {
      log::Warn("shot at t = {:.1f} s: no camera delivered an image; nothing written", timestamp_s);
    }
    summary.late += report.late;
    summary.skew_exceeded += report.skew_exceeded;
    for (std::size_t i = 0; i < slots.size(); ++i) {
      Slot& s = slots[i];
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
      shots.SetCameraStats(summary.run_id, row);
      report.cameras.push_back({s.camera.id, s.up(), row});
      if (got[i].status == GrabStatus::kOk) report.images[s.camera.id] = got[i].image;
    }
    if (on_shot) on_shot(report);
    next += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(interval));
    if (next < Clock::now()) next = Clock::now();  // late: the next shot goes at once
  }

  for (Slot& s : slots) {
    Accumulate(s);
    if (s.up()) s.stats.seconds += Seconds(Clock::now() - s.up_since);
    if (s.source) s.source->Stop();
    shots.SetCameraStats(summary.run_id, s.stats);
    summary.cameras.push_back(s.stats);
  }
  for (Slot& s : slots) {
    if (s.reopening.valid()) {
      try {
        s.reopening.get();
      } catch (const std::exception&) {
      }
    }
  }
  summary.seconds = Seconds(Clock::now() - start);
  summary.cpu_seconds = CpuSeconds() - cpu0;
  if (!start_delays.empty()) {
    std::sort(start_delays.begin(), start_delays.end());
    const auto at = [&](double q) {
      return start_delays[static_cast<std::size_t>(
          q * static_cast<double>(start_delays.size() - 1) + 0.5)];
    };
    summary.start_delay_median_ms = at(0.5);
    summary.start_delay_p99_ms = at(0.99);
    summary.start_delay_max_ms = start_delays.back();
  }
  runs.FinishRun(summary.run_id, stopped() ? RunStatus::kInterrupted : RunStatus::kFinished);
  return summary;
}

}  // namespace tubescope
