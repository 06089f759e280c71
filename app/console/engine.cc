#include "app/console/engine.h"

#include <opencv2/imgcodecs.hpp>

#include <set>

#include "acquisition/live/shot_store.h"
#include "core/database/event_store.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "core/util/version.h"

namespace tubescope::console {

std::string ToString(RunState s) {
  switch (s) {
    case RunState::kIdle:
      return "ready";
    case RunState::kRunning:
      return "running";
    case RunState::kPaused:
      return "paused";
    case RunState::kFinishing:
      return "finishing (measuring the shots taken)";
    case RunState::kStopped:
      return "stopped";
  }
  return "?";
}

Engine::Engine(EngineOptions options, EngineNotify notify)
    : options_(std::move(options)), notify_(std::move(notify)) {
  if (options_.mode == Mode::kLive) {
    PrepareRecordForAcquisition(options_.record_dir, options_.rig_yaml);
  }
  const TestRecord record = TestRecord::Open(options_.record_dir);
  record.PrepareResults();
  db_ = Database::Open(record.database_path());
  interval_s_ = options_.interval_s > 0. ? options_.interval_s : record.rig().acquisition.interval_s;
  if (options_.mode != Mode::kRecord) thread_ = std::thread([this] { Supervise(); });
}

Engine::~Engine() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  pause_ = true;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

RunState Engine::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

double Engine::interval_s() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return interval_s_;
}

void Engine::Emit(EngineEvent e) {
  if (notify_) notify_(e);
}

void Engine::Start() {
  if (options_.mode == Mode::kRecord) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (state_ != RunState::kIdle && state_ != RunState::kPaused) return;
    state_ = RunState::kRunning;
  }
  wake_.notify_all();
  Emit({EngineEvent::kState, -1, {}, ToString(RunState::kRunning)});
}

void Engine::Pause() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (state_ != RunState::kRunning) return;
    state_ = RunState::kPaused;
  }
  pause_ = true;
  Emit({EngineEvent::kState, -1, {}, ToString(RunState::kPaused)});
}

void Engine::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (state_ == RunState::kFinishing || state_ == RunState::kStopped) return;
    state_ = RunState::kFinishing;
  }
  pause_ = true;
  wake_.notify_all();
  Emit({EngineEvent::kState, -1, {}, ToString(RunState::kFinishing)});
}

void Engine::SetInterval(double seconds) {
  if (!(seconds > 0.)) return;
  bool running = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    interval_s_ = seconds;
    running = state_ == RunState::kRunning;
  }
  // The recorder keeps its interval: it ends after the current shot and restarts with this one.
  if (running && options_.mode == Mode::kLive) pause_ = true;
}

void Engine::Supervise() {
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait(lock, [&] { return quit_ || state_ != RunState::kIdle; });
  if (quit_ || state_ == RunState::kFinishing) {  // stopped before it started
    state_ = RunState::kStopped;
    lock.unlock();
    Emit({EngineEvent::kState, -1, {}, ToString(RunState::kStopped)});
    return;
  }
  lock.unlock();
  const TestRecord record = TestRecord::Open(options_.record_dir);
  {
    std::lock_guard<std::mutex> db_lock(mutex_);
    run_id_ = RunStore(*db_).BeginRun(
        {"console", SoftwareVersion(), OptionsJson(LiveProcessingOptions{}.process)});
  }
  LiveProcessingOptions lo;
  lo.controller_log = options_.controller_log;
  lo.log_offset_s = options_.log_offset_s;
  try {
    processor_ = std::make_unique<LiveProcessor>(
        record, run_id_, lo, [this](const LiveResult& r) {
          {
            std::lock_guard<std::mutex> stats_lock(mutex_);
            stats_.latency_s.push_back(r.latency_s);
          }
          EngineEvent e{EngineEvent::kMeasured,
                        r.processed.frame,
                        {},
                        r.processed.ok ? "" : r.processed.message};
          e.alarms = r.alarms;
          Emit(std::move(e));
        });
  } catch (const std::exception& e) {
    Emit({EngineEvent::kError, -1, {}, std::string("shots are not measured: ") + e.what()});
  }
  for (;;) {
    lock.lock();
    wake_.wait(lock, [&] { return quit_ || state_ == RunState::kRunning ||
                                  state_ == RunState::kFinishing; });
    if (quit_ || state_ == RunState::kFinishing) break;
    lock.unlock();
    pause_ = false;
    options_.mode == Mode::kLive ? Acquire() : Follow();
    lock.lock();
    if (options_.count > 0 && shots_ >= options_.count && state_ == RunState::kRunning) {
      state_ = RunState::kFinishing;
      lock.unlock();
      Emit({EngineEvent::kState, -1, {}, ToString(RunState::kFinishing)});
      lock.lock();
    }
    lock.unlock();
  }
  const bool stop = quit_;
  lock.unlock();
  Finish(stop);
}

void Engine::Finish(bool stop) {
  std::size_t left = 0;
  if (processor_) left = processor_->Finish(stop).size();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.left = left;
    if (processor_) stats_.counts = processor_->counts();
    RunStore(*db_).FinishRun(run_id_, stop ? RunStatus::kInterrupted : RunStatus::kFinished);
    state_ = RunState::kStopped;
  }
  std::string msg = ToString(RunState::kStopped);
  if (left > 0) msg += " (" + std::to_string(left) + " shots left for `tubescope process`)";
  if (processor_ && !processor_->fatal_error().empty()) msg += ": " + processor_->fatal_error();
  Emit({EngineEvent::kState, -1, {}, msg});
}

void Engine::Acquire() {
  RecorderOptions o;
  o.interval_s = interval_s();
  o.count = options_.count > 0 ? options_.count - shots_ : 0;
  try {
    const auto on_shot = [&](const ShotResult& r) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++shots_;
      }
      if (processor_ && r.cameras_ok > 0) processor_->Submit(r.frame, r.triggered_at);
      EngineEvent e{EngineEvent::kShot, r.frame};
      for (const CameraHealth& c : r.cameras) e.health[c.id] = c.up;
      e.images = r.images;
      if (!r.missing.empty()) e.message = "incomplete shot";
      Emit(std::move(e));
    };
    const RecorderSummary summary =
        RecordShots(options_.record_dir, options_.factory, o, on_shot, StopFlag(pause_));
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.recorder.push_back(summary);
  } catch (const std::exception& e) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (state_ == RunState::kRunning) state_ = RunState::kPaused;
    }
    Emit({EngineEvent::kError, -1, {}, std::string("acquisition stopped: ") + e.what()});
  }
}

void Engine::Follow() {
  // The record's shots not measured yet (those done before are left alone), then the new ones.
  const TestRecord record = TestRecord::Open(options_.record_dir);
  std::set<int>& seen = followed_;
  if (seen.empty()) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const FrameRow& f : RunStore(*db_).Frames()) {
      if (f.status == FrameStatus::kDone) seen.insert(f.frame);
    }
  }
  while (!pause_) {
    int newest = -1;
    for (const FrameEntry& e : record.Frames()) {
      if (!seen.insert(e.frame).second) continue;
      if (processor_) processor_->Submit(e.frame);
      newest = e.frame;
      std::lock_guard<std::mutex> lock(mutex_);
      ++shots_;
    }
    if (newest >= 0) Emit({EngineEvent::kShot, newest});
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (options_.count > 0 && shots_ >= options_.count) return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

EngineStats Engine::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::optional<int> Engine::LatestShot() const {
  const auto frames = TestRecord::Open(options_.record_dir).Frames();
  if (frames.empty()) return std::nullopt;
  return frames.back().frame;
}

std::optional<int> Engine::Mark(const std::string& text, std::optional<int> shown) {
  const std::optional<int> frame = shown ? shown : LatestShot();
  if (!frame) return std::nullopt;
  std::lock_guard<std::mutex> lock(mutex_);
  EventStore(*db_).Add({EventKind::kMark, frame, "", text,
                        run_id_ > 0 ? std::optional<std::int64_t>(run_id_) : std::nullopt});
  return frame;
}

void Engine::Note(const std::string& text, std::optional<int> shown) {
  const std::optional<int> frame = shown ? shown : LatestShot();
  std::lock_guard<std::mutex> lock(mutex_);
  EventStore(*db_).Add({EventKind::kNote, frame, "", text,
                        run_id_ > 0 ? std::optional<std::int64_t>(run_id_) : std::nullopt});
}

std::optional<TestShot> Engine::GoNoGoShot() {
  const TestRecord record = TestRecord::Open(options_.record_dir);
  if (options_.mode == Mode::kLive && state() == RunState::kIdle && options_.factory) {
    return TakeTestShot(record.rig(), options_.factory);
  }
  const std::optional<int> frame = LatestShot();
  if (!frame) return std::nullopt;
  TestShot shot;
  for (const Camera& c : record.rig().cameras) {
    cv::Mat image = cv::imread(record.frame_image(*frame, c.id).string(), cv::IMREAD_UNCHANGED);
    if (image.empty()) {
      shot.failures[c.id] = "no image in shot " + std::to_string(*frame);
    } else {
      shot.images[c.id] = image;
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  for (const ShotRow& r : ShotStore(*db_).Shots()) {
    if (r.frame == *frame && r.skew_ms) shot.skew_ms = *r.skew_ms;
  }
  return shot;
}

}  // namespace tubescope::console
