// The displacement and strain fields of a processed record (docs/tracking.md): after the
// frames are measured, every done frame's material points are followed from the reference
// frame in frame order (forward from the reference, then backward for frames before it), each
// frame's field written to results/fields/NNNNNN.field and indexed in the database in one
// transaction. Resumable: a frame whose stored field was made from the same reference, options
// and frame result is kept, and the next frame starts from its stored seeds, so a resumed run
// gives the fields of one uninterrupted run. A frame whose field cannot be made is listed with
// the reason and the others go on.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis/fields/field_tracker.h"
#include "analysis/processing/record_processing.h"
#include "analysis/results/field_store.h"
#include "core/database/database.h"
#include "core/database/load_history_store.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "core/util/progress.h"
#include "core/util/stop_flag.h"

namespace tubescope {

struct FieldSummary {
  bool ran = false;     // there was a done reference frame to start from
  std::string why_not;  // when !ran
  int reference_frame = -1;
  int points = 0;       // material points of the reference's grid
  int computed = 0;     // fields made in this run
  int reused = 0;       // current fields left alone
  int not_started = 0;  // left for the next run because `stop` was set
  std::vector<std::pair<int, std::string>> failures;  // frame, reason
  double seconds = 0.;                                // this run's field work
  double seconds_per_frame = 0.;
  // The last frame in order with a field: its followed share and peak hoop strain.
  int last_frame = -1;
  int last_followed = 0;
  int last_reference_updates = 0, last_reanchors = 0;  // counted up to the last frame
  double peak_e_hoop = 0., peak_height_mm = 0., peak_angle_deg = 0.;
  bool has_peak = false;
};

// Relative path (inside results/) of a frame's field file.
std::string FieldPath(int frame);

// The fields' reference: the done frame `o.reference_frame` (or the first done frame) with its
// stored corrected cylinder, and (`reference_run`) the run that measured it; none with the
// reason in `why`.
std::optional<FieldReference> FindFieldReference(Database& db, const Rig& rig,
                                                 const FieldOptions& o, std::string& why,
                                                 std::optional<std::int64_t>* reference_run);

// Makes and stores single frames' fields against one reference, for `process` and the live
// path: the tracker is made (the reference frame's images read) when the first field is.
class FieldMaker {
 public:
  FieldMaker(const TestRecord& record, Database& db, std::int64_t run_id, const ProcessOptions& o,
             FieldReference reference, std::optional<std::int64_t> reference_run);
  ~FieldMaker();
  FieldMaker(const FieldMaker&) = delete;
  FieldMaker& operator=(const FieldMaker&) = delete;

  // Its stored field was made with this reference and these options from the frame's present
  // result (`row`), and its file is there.
  bool Current(int frame, const FrameRow& row) const;
  // The latest frame before `frame` (not before the reference) with a field of this signature.
  std::optional<int> LatestCurrentBefore(int frame) const;
  // Tracks `frame` from frame `seed`'s stored seeds (the reference's own for the reference),
  // writes its file and commits its rows; returns them (and, with `field`, the field itself).
  // `images`: the frame's images already decoded (else they are read from the record).
  // Throws Error for the frame (images, tracking), StoreError for the database.
  FieldFrameRow Compute(int frame, const FrameRow& row, int seed, FrameField* field = nullptr,
                        const std::map<std::string, cv::Mat>* images = nullptr);
  std::size_t points() const;
  double total_seconds() const { return total_seconds_; }
  int reference_frame() const { return reference_.frame; }

 private:
  const FrameEntry& Entry(int frame);  // from the index, read again for a frame not yet seen
  // Whether the loading history puts the camera time at zero load (FieldOptions).
  bool AtZeroLoad(double timestamp_s);
  const TestRecord& record_;
  Database& db_;
  std::int64_t run_id_;
  const ProcessOptions& options_;
  FieldReference reference_;
  std::string signature_;
  std::map<int, FrameEntry> entries_;
  std::unique_ptr<FieldTracker> tracker_;
  int seeds_of_ = -1;  // the frame whose seeds the tracker holds (-1: none)
  // The stagger shifts applied at the reference and at seeds_of_'s frame (HoldShifts).
  std::vector<AppliedShift> reference_shifts_, held_;
  std::optional<std::optional<StoredLoadHistory>> history_;  // read once
  double largest_load_ = 0., largest_displacement_ = 0.;
  double total_seconds_ = 0.;
};

// Throws StoreError when the database fails; every other failure is a frame's (listed) or, for
// the reference frame, the reason no field was made (why_not).
FieldSummary ProcessFields(const TestRecord& record, Database& db, std::int64_t run_id,
                           const ProcessOptions& options, const ProgressCallback& progress = {},
                           StopFlag stop = {});

// "fields: ..." lines for the command's report.
std::string FieldReport(const FieldSummary& s);

}  // namespace tubescope
