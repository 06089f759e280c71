#include "analysis/processing/field_processing.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <map>
#include <memory>

#include <fmt/core.h>

#include "analysis/fields/field_tracker.h"
#include "analysis/results/field_store.h"
#include "analysis/results/result_store.h"
#include "core/database/load_history_store.h"
#include "core/database/run_store.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "core/util/options_json.h"

namespace tubescope {
namespace fs = std::filesystem;

std::string FieldPath(int frame) { return fmt::format("fields/{:06d}.field", frame); }

namespace {

double SecondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The reference frame's corrected cylinder and its specimen frame; Error when it has none.
FieldReference LoadReference(const Rig& rig, const ResultStore& results, int frame) {
  for (const CylinderRow& c : results.Cylinders(frame)) {
    if (c.method == Method::kCorrected) return MakeFieldReference(frame, c, rig);
  }
  throw Error(fmt::format("reference frame {}: no corrected cylinder stored", frame));
}

// What makes a field: the options, the reference frame and the run that measured it.
std::string Signature(const FieldOptions& o, int reference, std::optional<std::int64_t> ref_run) {
  FieldOptions f = o;
  f.enabled = true;
  f.reference_frame = reference;
  return options::ToJson(f) + fmt::format(" reference run {}", ref_run.value_or(-1));
}

FieldFrameRow ToRow(const FrameField& field, std::int64_t run_id,
                    std::optional<std::int64_t> frame_run, const std::string& signature,
                    double seconds) {
  FieldFrameRow r;
  r.frame = field.frame;
  r.reference_frame = field.reference_frame;
  r.run_id = run_id;
  r.frame_run_id = frame_run;
  r.signature = signature;
  r.path = FieldPath(field.frame);
  r.points = static_cast<int>(field.points.size());
  r.followed = field.followed();
  r.with_strain = field.with_strain();
  if (const FieldPoint* p = field.PeakHoop()) {
    r.peak_e_hoop = p->e_hoop;
    r.peak_height_mm = p->y_ref;
    r.peak_angle_deg = p->angle_deg;
  }
  r.seconds = seconds;
  r.reference_updates = field.reference_updates;
  r.reanchors = field.reanchors;
  for (const CameraFieldStats& c : field.cameras) {
    r.cameras.push_back({c.camera, c.tracked, c.lost, c.median_zncc, c.reference_frame});
  }
  return r;
}

// The frames in tracking order: the reference, the later done frames ascending, then the
// earlier ones descending (each sequence seeded from the reference).
std::vector<std::vector<int>> Sequences(const std::map<int, FrameRow>& done, int reference) {
  std::vector<int> forward{reference}, backward;
  for (const auto& [f, row] : done) {
    if (f > reference) forward.push_back(f);
  }
  for (auto it = done.rbegin(); it != done.rend(); ++it) {
    if (it->first < reference) backward.push_back(it->first);
  }
  return {forward, backward};
}

// The summary's figures of the last frame (in frame order) that has a field.
void SummarizeLast(const FieldStore& store, FieldSummary& s) {
  const std::vector<FieldFrameRow> rows = store.Frames();
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) {
    if (it->reference_frame != s.reference_frame) continue;
    s.last_frame = it->frame;
    s.last_followed = it->followed;
    s.last_reference_updates = it->reference_updates;
    s.last_reanchors = it->reanchors;
    s.points = it->points;
    s.has_peak = it->peak_e_hoop.has_value();
    s.peak_e_hoop = it->peak_e_hoop.value_or(0.);
    s.peak_height_mm = it->peak_height_mm.value_or(0.);
    s.peak_angle_deg = it->peak_angle_deg.value_or(0.);
    return;
  }
}

}  // namespace

FieldMaker::FieldMaker(const TestRecord& record, Database& db, std::int64_t run_id,
                       const ProcessOptions& o, FieldReference reference,
                       std::optional<std::int64_t> reference_run)
    : record_(record),
      db_(db),
      run_id_(run_id),
      options_(o),
      reference_(std::move(reference)),
      signature_(Signature(o.fields, reference_.frame, reference_run)) {}

FieldMaker::~FieldMaker() = default;

bool FieldMaker::Current(int frame, const FrameRow& row) const {
  if (options_.force) return false;
  const auto stored = FieldStore(db_).Frame(frame);
  std::error_code ec;
  return stored && stored->signature == signature_ && stored->frame_run_id == row.run_id &&
         fs::exists(record_.ResultPath(stored->path), ec);
}

std::optional<int> FieldMaker::LatestCurrentBefore(int frame) const {
  return FieldStore(db_).LatestBefore(frame, reference_.frame, signature_);
}

const FrameEntry& FieldMaker::Entry(int frame) {
  if (!entries_.count(frame)) {
    for (FrameEntry& e : record_.Frames()) entries_.insert_or_assign(e.frame, std::move(e));
  }
  const auto it = entries_.find(frame);
  if (it == entries_.end()) throw Error(fmt::format("frame {} is not in the index", frame));
  return it->second;
}

FieldFrameRow FieldMaker::Compute(int frame, const FrameRow& row, int seed, FrameField* out,
                                  const std::map<std::string, cv::Mat>* images) {
  const auto t0 = std::chrono::steady_clock::now();
  const ResultStore results(db_);
  const auto images_of = [&](int f) {
    return images && f == frame ? *images : LoadFrameImages(record_, Entry(f));
  };
  const double hold_mm = options_.fields.stagger_hold_mm;
  if (!tracker_) {
    const Calibration cal = Calibration::Load(record_.calibration_yaml_path());
    reference_shifts_ = HoldShifts(EstimatedShifts(results.FrameStagger(reference_.frame)),
                                   reference_.frame, {}, reference_.frame, hold_mm);
    tracker_ =
        std::make_unique<FieldTracker>(cal, record_.rig(), reference_, images_of(reference_.frame),
                                       ShiftsOf(reference_shifts_), options_.fields);
    tracker_->DrawCalibrations(options_.pipeline.uncertainty.samples,
                               options_.pipeline.uncertainty.seed);
    seeds_of_ = reference_.frame;
    held_ = reference_shifts_;
    const StrainOptions& strain = tracker_->options().strain;
    log::Info("fields: {} material points, strain window {:.1f} mm ({:.0f} px at {:.2f} px/mm)",
              tracker_->size(), strain.window_mm, strain.window_mm * tracker_->px_per_mm(),
              tracker_->px_per_mm());
  }
  FrameField field;
  std::vector<AppliedShift> applied = reference_shifts_;
  if (frame == reference_.frame) {
    field = tracker_->reference_field();
  } else {
    if (seeds_of_ != seed) {
      seeds_of_ = -1;  // a failure below leaves the tracker's seeds undefined
      FrameField stored;
      if (seed != reference_.frame) stored = ReadFieldFile(record_.ResultPath(FieldPath(seed)));
      const FrameField& previous = seed == reference_.frame ? tracker_->reference_field() : stored;
      tracker_->Resume(previous, [this](int f) { return LoadFrameImages(record_, Entry(f)); });
      held_ = seed == reference_.frame ? reference_shifts_
                                       : stored.shifts.value_or(std::vector<AppliedShift>{});
    }
    seeds_of_ = -1;
    const FrameEntry& entry = Entry(frame);
    applied = HoldShifts(EstimatedShifts(results.FrameStagger(frame)), frame, held_,
                         reference_.frame, hold_mm);
    field =
        tracker_->Next(frame, images_of(frame), ShiftsOf(applied), AtZeroLoad(entry.timestamp_s));
  }
  field.shifts = applied;
  held_ = applied;
  seeds_of_ = frame;
  WriteFieldFile(record_.ResultPath(FieldPath(frame)), field);
  const double seconds = SecondsSince(t0);
  const FieldFrameRow stored = ToRow(field, run_id_, row.run_id, signature_, seconds);
  FieldStore(db_).Commit(stored);
  total_seconds_ += seconds;
  if (out) *out = std::move(field);
  return stored;
}

bool FieldMaker::AtZeroLoad(double timestamp_s) {
  const double fraction = options_.fields.reanchor_load_fraction;
  if (fraction <= 0.) return false;
  // Read once, and again for a frame past the log's end (live: the controller still writes).
  const bool past =
      history_ && *history_ && !(*history_)->history.samples.empty() &&
      timestamp_s - (*history_)->offset_s > (*history_)->history.samples.back().time_s;
  if (!history_ || past) {
    history_ = LoadHistoryStore(db_).Load();
    largest_load_ = largest_displacement_ = 0.;
    if (*history_) {
      for (const LoadSample& s : (*history_)->history.samples) {
        largest_load_ = std::max(largest_load_, std::abs(s.load_kN.value_or(0.)));
        largest_displacement_ = std::max(largest_displacement_, std::abs(s.displacement_mm));
      }
    }
  }
  if (!*history_) return false;  // none imported
  const auto at = InterpolateLoad((*history_)->history.samples, timestamp_s, (*history_)->offset_s);
  if (!at) return false;
  if (at->load_kN && largest_load_ > 0.) return std::abs(*at->load_kN) <= fraction * largest_load_;
  return largest_displacement_ > 0. &&
         std::abs(at->displacement_mm) <= fraction * largest_displacement_;
}

std::size_t FieldMaker::points() const { return tracker_ ? tracker_->size() : 0; }

std::optional<FieldReference> FindFieldReference(Database& db, const Rig& rig,
                                                 const FieldOptions& o, std::string& why,
                                                 std::optional<std::int64_t>* reference_run) {
  std::optional<FrameRow> first;
  for (const FrameRow& f : RunStore(db).Frames()) {
    if (f.status != FrameStatus::kDone) continue;
    if (o.reference_frame ? f.frame == *o.reference_frame : !first) first = f;
  }
  if (!first) {
    why = o.reference_frame
              ? fmt::format("the reference frame {} is not done (--reference)", *o.reference_frame)
              : "no frame is done";
    return std::nullopt;
  }
  if (reference_run) *reference_run = first->run_id;
  try {
    return LoadReference(rig, ResultStore(db), first->frame);
  } catch (const Error& e) {
    why = e.what();
    return std::nullopt;
  }
}

FieldSummary ProcessFields(const TestRecord& record, Database& db, std::int64_t run_id,
                           const ProcessOptions& o, const ProgressCallback& progress,
                           StopFlag stop) {
  FieldSummary s;
  RegisterRecordFrames(record, db);
  std::map<int, FrameRow> done;
  for (const FrameRow& f : RunStore(db).Frames()) {
    if (f.status == FrameStatus::kDone) done.emplace(f.frame, f);
  }
  std::optional<std::int64_t> reference_run;
  const auto reference = FindFieldReference(db, record.rig(), o.fields, s.why_not, &reference_run);
  if (!reference) return s;
  s.reference_frame = reference->frame;
  FieldMaker maker(record, db, run_id, o, *reference, reference_run);
  std::size_t finished = 0;
  for (const std::vector<int>& sequence : Sequences(done, s.reference_frame)) {
    int seed = s.reference_frame;
    for (const int f : sequence) {
      if (maker.Current(f, done.at(f))) {
        ++s.reused;
        seed = f;
      } else if (stop.Requested()) {
        ++s.not_started;
      } else {
        try {
          maker.Compute(f, done.at(f), seed);
          ++s.computed;
          seed = f;
        } catch (const StoreError&) {
          throw;
        } catch (const std::exception& e) {
          if (f == s.reference_frame) {
            s.why_not = e.what();
            return s;
          }
          s.failures.emplace_back(f, e.what());
          log::Warn("frame {}: no field: {}", f, e.what());
        }
      }
      Report(progress, {"fields", ++finished, done.size(), fmt::format("frame {}", f)});
    }
  }
  s.ran = true;
  s.seconds = maker.total_seconds();
  s.seconds_per_frame = s.computed > 0 ? s.seconds / s.computed : 0.;
  SummarizeLast(FieldStore(db), s);
  return s;
}

std::string FieldReport(const FieldSummary& s) {
  if (!s.ran) return "fields: none made: " + s.why_not + "\n";
  std::string out = fmt::format(
      "fields (reference frame {}, {} material points): {} made, {} current (kept), {} failed",
      s.reference_frame, s.points, s.computed, s.reused, s.failures.size());
  if (s.computed > 0) out += fmt::format(", {:.2f} s per frame", s.seconds_per_frame);
  out += "\n";
  if (s.last_frame >= 0) {
    out += fmt::format("  frame {}: {} of {} points followed", s.last_frame, s.last_followed,
                       s.points);
    if (s.last_reference_updates > 0 || s.last_reanchors > 0) {
      out += fmt::format(" ({} reference updates, {} re-anchored)", s.last_reference_updates,
                         s.last_reanchors);
    }
    if (s.has_peak) {
      out += fmt::format("; peak hoop strain {:.0f} microstrain at {:.0f} mm, {:.0f} deg",
                         1e6 * s.peak_e_hoop, s.peak_height_mm, s.peak_angle_deg);
    }
    out += "\n";
  }
  for (const auto& [frame, reason] : s.failures) {
    out += fmt::format("NO FIELD frame {}: {}\n", frame, reason);
  }
  if (s.not_started > 0) out += fmt::format("  {} fields left for the next run\n", s.not_started);
  return out;
}

}  // namespace tubescope
