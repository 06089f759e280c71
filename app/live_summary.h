// What `acquire`, `monitor` and `console` print when a live run ends.
#pragma once

#include <vector>

#include "acquisition/live/shot_recorder.h"

namespace tubescope::app {

// Shots (complete, incomplete, late, over the skew tolerance), time, CPU, the shots' start
// after their tick (median, p99, max) and a table per camera.
void PrintRecorderSummary(const RecorderSummary& s);
// "<what>: median .. p95 .. max .. (N frames)".
void PrintLatencies(const char* what, std::vector<double> values, const char* unit);

}  // namespace tubescope::app
