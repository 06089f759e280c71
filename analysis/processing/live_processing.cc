#include "analysis/processing/live_processing.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "analysis/results/result_store.h"
#include "analysis/surface/surface_mesh.h"
#include "core/database/event_store.h"
#include "core/database/load_history_store.h"
#include "core/database/run_store.h"
#include "core/util/error.h"
#include "core/util/log.h"

namespace tubescope {

LiveProcessor::LiveProcessor(const TestRecord& record, std::int64_t run_id,
                             const LiveProcessingOptions& options, LiveResultCallback on_result)
    : record_(record),
      options_(options),
      on_result_(std::move(on_result)),
      run_id_(run_id),
      drift_(record.rig().drift.alarm_mm),
      bulge_(options.bulge_baseline_frames),
      instruments_(CollectInstruments(record.rig(), record.rig_path(), {}, {})) {
  options_.process.first_frame.reset();
  options_.process.last_frame.reset();
  options_.process.jobs = 1;
  db_ = Database::Open(record_.database_path());
  processor_ = std::make_unique<RecordProcessor>(record_, *db_, run_id, options_.process);
  thread_ = std::thread([this] { Run(); });
}

LiveProcessor::~LiveProcessor() {
  if (thread_.joinable()) Finish(true);
}

void LiveProcessor::Submit(int frame, Clock::time_point shot_time) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closing_) return;
    fresh_.emplace_back(frame, shot_time);
    while (fresh_.size() > std::max<std::size_t>(1, options_.queue_capacity)) {
      backlog_.insert(fresh_.front());
      fresh_.pop_front();
    }
  }
  wake_.notify_one();
}

std::set<int> LiveProcessor::Finish(bool stop) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
    stopping_ = stop;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  std::set<int> left;
  for (const auto& f : fresh_) left.insert(f.first);
  for (const auto& b : backlog_) left.insert(b.first);
  return left;
}

std::string LiveProcessor::fatal_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return fatal_;
}

LiveProcessor::Counts LiveProcessor::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

// The newest fresh shot, else the oldest of the backlog; false when there is nothing more to do.
bool LiveProcessor::Next(int* frame, Clock::time_point* shot_time, bool* backfill) {
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait(lock, [&] { return stopping_ || !fresh_.empty() || !backlog_.empty() || closing_; });
  if (stopping_) return false;
  if (!fresh_.empty()) {
    std::tie(*frame, *shot_time) = fresh_.back();
    fresh_.pop_back();
    *backfill = false;
    return true;
  }
  if (!backlog_.empty()) {
    std::tie(*frame, *shot_time) = *backlog_.begin();
    backlog_.erase(backlog_.begin());
    *backfill = true;
    return true;
  }
  return false;  // closing and nothing left
}

void LiveProcessor::RecordEvents(LiveResult& r) {
  EventStore events(*db_);
  const FrameProcessResult& a = r.processed;
  if (!a.ok) {
    events.Add({EventKind::kFrameFailed, a.frame, "", a.message, run_id_});
    return;
  }
  for (const Stagger& st : a.result.stagger) {
    for (DriftAlarm& alarm :
         drift_.Observe(a.frame, st.pair, Eigen::Vector2d(st.px_mm, st.pz_mm))) {
      events.Add({EventKind::kAlarm, alarm.frame, alarm.pair, alarm.message, run_id_});
      r.alarms.push_back(std::move(alarm));
    }
  }
  if (options_.watch_bulge) WatchBulge(r, events);
  if (!options_.controller_log.empty()) FollowLog(r);
}

// A frame's mesh as process stored it (empty without one); throws InputError when unreadable.
std::optional<TriangleMesh> LiveProcessor::StoredMesh(int frame) const {
  for (const Artifact& art : ResultStore(*db_).Artifacts(frame)) {
    if (art.kind == "mesh") return LoadPly(record_.results_dir() / art.path);
  }
  return std::nullopt;
}

// A run that resumes a record (frames already done before it) takes its reference and its
// band's baseline from the record's first done frames, not from its own first shot, which may
// already be bulged.
void LiveProcessor::SeedBulgeWatch(int first_live_frame) {
  bulge_seeded_ = true;
  int wanted = 1 + options_.bulge_baseline_frames;
  for (const FrameRow& f : RunStore(*db_).Frames()) {
    if (wanted == 0 || f.frame >= first_live_frame) break;
    if (f.status != FrameStatus::kDone) continue;
    try {
      if (const auto mesh = StoredMesh(f.frame)) {
        bulge_.Observe(f.frame, *mesh);
        --wanted;
      }
    } catch (const std::exception& e) {
      log::Warn("frame {}: not used for the bulge's reference: {}", f.frame, e.what());
    }
  }
}

void LiveProcessor::WatchBulge(LiveResult& r, EventStore& events) {
  const int frame = r.processed.frame;
  if (!bulge_seeded_) SeedBulgeWatch(frame);
  if (!r.processed.mesh) return;  // failed, or no mesh made
  BulgeWatch::Observation o = bulge_.Observe(frame, *r.processed.mesh);
  r.bulge = std::move(o.bulge);
  r.bulge_beyond = o.beyond;
  if (o.onset_frame) {
    events.Add({EventKind::kAlarm, *o.onset_frame, "", o.message, run_id_});
    r.bulge_onset = o.message;
  }
}

// The log is read again only when its size or time changed; a read that fails (a line half
// written as the controller appends) keeps the last good one and says so once.
void LiveProcessor::FollowLog(LiveResult& r) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(options_.controller_log, ec);
  const auto mtime = std::filesystem::last_write_time(options_.controller_log, ec);
  if (!ec && (size != log_.size || mtime != log_.mtime)) {
    log_.size = size;
    log_.mtime = mtime;
    try {
      StoredLoadHistory stored;
      stored.history = ReadControllerLog(options_.controller_log, options_.log_columns, true);
      stored.offset_s = options_.log_offset_s;
      stored.sync_note = "followed live by monitor";
      LoadHistoryStore(*db_).Replace(stored, run_id_);
      log_.history = std::move(stored.history);
      log_.problem.clear();
    } catch (const InputError& e) {
      if (log_.problem != e.what()) r.log_problem = e.what();
      log_.problem = e.what();
    }
  } else if (ec && log_.problem != ec.message()) {
    r.log_problem = options_.controller_log.string() + ": " + ec.message();
    log_.problem = ec.message();
  }
  if (!log_.history) return;
  const auto loads =
      JoinFrames(log_.history->samples, options_.log_offset_s, {{r.processed.frame, r.timestamp_s}},
                 record_.rig().specimen.height_mm.value_or(0.));
  if (!loads.empty() && loads.front().in_log) r.load = loads.front();
}

void LiveProcessor::MakeField(LiveResult& r, const std::map<std::string, cv::Mat>& images) {
  const FieldOptions& o = options_.process.fields;
  if (!o.enabled) return;
  try {
    if (!fields_) {
      std::optional<std::int64_t> reference_run;
      const auto reference =
          FindFieldReference(*db_, record_.rig(), o, r.field_problem, &reference_run);
      if (!reference) return;
      fields_ = std::make_unique<FieldMaker>(record_, *db_, run_id_, options_.process, *reference,
                                             reference_run);
    }
    const int frame = r.processed.frame;
    if (frame < fields_->reference_frame()) {
      r.field_problem = fmt::format("before the reference frame {}", fields_->reference_frame());
      return;
    }
    const auto row = RunStore(*db_).Frame(frame);
    if (!row) return;
    // The latest earlier field seeds it (shots skipped or back-filled are searched for).
    const int seed = fields_->LatestCurrentBefore(frame).value_or(fields_->reference_frame());
    FrameField field;
    r.field = fields_->Compute(frame, *row, seed, instruments_.empty() ? nullptr : &field,
                               images.empty() ? nullptr : &images);
    ReadInstruments(field, r);
  } catch (const StoreError&) {
    throw;
  } catch (const std::exception& e) {
    r.field_problem = e.what();
  }
}

void LiveProcessor::ReadInstruments(const FrameField& field, LiveResult& r) const {
  if (instruments_.empty()) return;
  for (const GaugeSpec& g : instruments_.gauges) r.gauges.emplace_back(g.name, ReadGauge(g, field));
  for (const ExtensometerSpec& e : instruments_.extensometers) {
    r.extensometers.emplace_back(e.name, ReadExtensometer(e, field));
  }
}

void LiveProcessor::Run() {
  // Lower this thread's priority (and that of the pair threads it starts, which inherit it):
  // on a 2-core machine the shot loop must keep its schedule while a frame is measured.
  if (options_.nice > 0) {
    setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), options_.nice);
  }
  RunStore runs(*db_);
  std::map<int, FrameEntry> index;
  int frame = 0;
  Clock::time_point shot_time;
  bool backfill = false;
  while (Next(&frame, &shot_time, &backfill)) {
    LiveResult r;
    r.backfilled = backfill;
    std::map<std::string, cv::Mat> images;  // the frame's, decoded once for both stages
    try {
      // index.csv is read again only when a frame is not in the copy read last.
      if (!index.count(frame)) {
        for (const FrameEntry& e : record_.Frames()) index.insert_or_assign(e.frame, e);
      }
      const auto entry = index.find(frame);
      if (entry == index.end()) {
        throw Error("frame " + std::to_string(frame) + " is not in the index");
      }
      runs.RegisterFrame(entry->second.frame, entry->second.timestamp_s);
      r.timestamp_s = entry->second.timestamp_s;
      r.processed = processor_->Process(entry->second, &images);
    } catch (const StoreError& e) {
      // The database itself is broken: nothing more can be stored; Finish() reports it.
      std::lock_guard<std::mutex> lock(mutex_);
      fatal_ = e.what();
      stopping_ = true;
      break;
    } catch (const std::exception& e) {
      r.processed.frame = frame;
      r.processed.ok = false;
      r.processed.message = e.what();
    }
    try {
      if (r.processed.ok) MakeField(r, images);
      RecordEvents(r);
    } catch (const StoreError& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      fatal_ = e.what();
      stopping_ = true;
      break;
    }
    r.latency_s = std::chrono::duration<double>(Clock::now() - shot_time).count();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      r.processed.ok ? ++counts_.processed : ++counts_.failed;
      counts_.backfilled += backfill;
      r.waiting = fresh_.size() + backlog_.size();
    }
    if (on_result_) on_result_(r);
  }
}

}  // namespace tubescope
