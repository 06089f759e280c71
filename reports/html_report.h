// `tubescope report`: a self-contained folder (report.html + PNGs beside it) with the rig and
// calibration summary, the metrics table against the laser, the diameter-vs-time chart of
// every section (paper Fig. 20), the stagger correction over time, the bulge amplitude over
// time, the deformation of the last frame (five views) and unwrapped radial maps of the first
// and last frames against the first frame's cylinder, failed frames with their reasons, and
// the software version and options of the runs; the error metrics per section (Fig. 21) and
// the processing time per frame as charts, each chart as PNG and SVG; optionally the whole
// test as a PNG sequence with a GIF / MP4. Needs an X display for VTK (xvfb-run).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/database/database.h"
#include "core/record/test_record.h"
#include "core/util/options.h"
#include "core/util/progress.h"
#include "reports/frame_meshes.h"
#include "reports/measurement_report.h"

namespace tubescope {

struct ReportOptions {
  std::filesystem::path out_dir;  // empty = results/report
  DeviationReference reference = DeviationReference::kFirstFrame;
  bool sequence = false;    // also the per-frame PNG sequence (+ GIF / MP4 with ffmpeg)
  bool svg = true;          // every chart also as SVG beside its PNG
  std::vector<int> frames;  // frames rendered in detail; empty = the first and last done
  // The measurement report's inputs (measurement_report.h): its tables in the report; none: not.
  std::optional<MeasurementReportInputs> measurement;

  void Check() const;  // throws OptionError naming the field
};

struct ReportResult {
  std::filesystem::path html;
  int images = 0;  // PNG and SVG files written (the sequence's not counted)
  int frames_done = 0;
  int sequence_frames = 0;
  std::string animation_note;
};

ReportResult WriteReport(const TestRecord& record, Database& db, const ReportOptions& options,
                         const ProgressCallback& progress = {});

}  // namespace tubescope
