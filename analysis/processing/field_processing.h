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
#include <string>
#include <utility>
#include <vector>

#include "analysis/processing/record_processing.h"
#include "core/database/database.h"
#include "core/record/test_record.h"
#include "core/util/progress.h"
#include "core/util/stop_flag.h"

namespace tubescope {

struct FieldSummary {
  bool ran = false;  // there was a done reference frame to start from
  std::string why_not;  // when !ran
  int reference_frame = -1;
  int points = 0;    // material points of the reference's grid
  int computed = 0;  // fields made in this run
  int reused = 0;    // current fields left alone
  int not_started = 0;  // left for the next run because `stop` was set
  std::vector<std::pair<int, std::string>> failures;  // frame, reason
  double seconds = 0.;        // this run's field work
  double seconds_per_frame = 0.;
  // The last frame in order with a field: its followed share and peak hoop strain.
  int last_frame = -1;
  int last_followed = 0;
  double peak_e_hoop = 0., peak_height_mm = 0., peak_angle_deg = 0.;
  bool has_peak = false;
};

// Relative path (inside results/) of a frame's field file.
std::string FieldPath(int frame);

// Throws StoreError when the database fails; every other failure is a frame's (listed) or, for
// the reference frame, the reason no field was made (why_not).
FieldSummary ProcessFields(const TestRecord& record, Database& db, std::int64_t run_id,
                           const ProcessOptions& options, const ProgressCallback& progress = {},
                           StopFlag stop = {});

// "fields: ..." lines for the command's report.
std::string FieldReport(const FieldSummary& s);

}  // namespace tubescope
