// `tubescope report`: a self-contained folder (report.html + PNGs beside it) with the rig and
// calibration summary, the metrics table against the laser, the diameter-vs-time chart of
// every section (paper Fig. 20), the stagger correction over time, the bulge amplitude over
// time, the deformation of the last frame (five views) and unwrapped radial maps of the first
// and last frames against the first frame's cylinder, failed frames with their reasons, and
// the software version and options of the runs. Needs an X display for VTK (xvfb-run).
#pragma once

#include <filesystem>
#include <string>

#include "core/progress.h"
#include "core/store.h"
#include "core/test_record.h"

namespace tubescope {

struct ReportOptions {
  std::filesystem::path out_dir;  // empty = results/report
};

struct ReportResult {
  std::filesystem::path html;
  int images = 0;
  int frames_done = 0;
};

ReportResult WriteReport(const TestRecord& record, const Store& store, const ReportOptions& options,
                         const ProgressCallback& progress = {});

}  // namespace tubescope
