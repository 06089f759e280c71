// The loading frame's log: a controller's export read as it comes — title lines
// before the header, a units row under it or units in the header ("Load (kN)"), comma, tab,
// semicolon or space separated, quoted or not, decimal point or comma, MTS 793's
// "MTS793|MPT|..." first line naming its separators — converted to s, mm and kN, and joined to
// the cameras' frames by a clock offset (docs/load-history.md). Reading: controller_log.cc;
// the join and the offset's estimate: load_history.cc.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/record/test_record.h"

namespace tubescope {

struct LoadSample {
  double time_s = 0.;  // the controller's clock
  double displacement_mm = 0.;
  std::optional<double> load_kN;
  std::optional<int> cycle;  // the controller's own count, where it logs one
};

// Which columns to take: a header name (case-insensitive, without its unit) or a 1-based
// index; empty: found by name (time; displacement, position, stroke, extension; load, force;
// cycle, count). Time and displacement are required, load and cycle optional.
struct LoadColumns {
  std::string time, displacement, load, cycle;
};

struct LoadHistory {
  std::string source;              // the file's name
  std::string layout;              // "mts793", "table" (header [+ units row] + data)
  std::vector<std::string> title;  // the lines above the header
  std::string time_column, displacement_column, load_column, cycle_column;  // as in the header
  std::string time_unit, displacement_unit, load_unit;  // as in the file ("" where not given)
  std::vector<LoadSample> samples;                      // in time order, converted to s, mm, kN
};

// Throws InputError naming the file (and line, column or unit) and what was expected.
// `growing`: the controller is still writing the file, so a last line without its newline is
// half written and left out (monitor --controller-log).
LoadHistory ReadControllerLog(const std::filesystem::path& file, const LoadColumns& columns = {},
                              bool growing = false);

// Factor to s / mm / kN of a unit as controllers write it ("sec", "(mm)", "[N]", "lbf", ...);
// nullopt for an unknown one. `quantity`: "time", "displacement" or "load".
std::optional<double> UnitFactor(const std::string& quantity, const std::string& unit);

// The history at the cameras' time t (controller time t - offset_s), linear between samples;
// nullopt outside the log.
struct LoadAt {
  double displacement_mm = 0.;
  std::optional<double> load_kN;
  std::optional<int> cycle;
};
std::optional<LoadAt> InterpolateLoad(const std::vector<LoadSample>& samples, double t_camera_s,
                                      double offset_s);

// Each frame's place in the loading history: the displacement and load at its time, the drift
// ratio (displacement over the specimen's height), the cycle (the controller's count where it
// logs one, else counted from the displacement: a cycle starts where it turns from pull to
// push), the half-cycle (push: displacement > 0, pull: < 0, beyond a dead band of 2 % of the
// largest |displacement|) and whether the frame is its half-cycle's peak (its largest
// |displacement| among that half-cycle's frames).
struct FrameLoad {
  int frame = 0;
  double timestamp_s = 0.;
  bool in_log = false;  // false: the frame lies outside the log's time span
  double displacement_mm = 0.;
  std::optional<double> load_kN;
  double drift_ratio = 0.;  // displacement / height (0 without a height)
  int cycle = 0;
  std::string half;  // "push", "pull" or "" (within the dead band)
  bool peak = false;
};
// `--sync auto`: the clock offset that best lines the log's displacement up with what the
// cameras measured of the same motion (e.g. the column's top sway per frame): the offset with
// the largest correlation (Pearson, over the frames inside the log, at least 3 and 80 % of
// them), searched over every offset that keeps them inside on the log's sample spacing, then
// refined to 1/20 of it. How well it is determined: the correlation there, the best
// correlation at least one frame interval away (a periodic history repeats), and the offsets
// around the best within 0.01 of its correlation.
struct FrameSignal {
  double timestamp_s = 0.;
  double value = 0.;
};
struct OffsetEstimate {
  bool ok = false;
  std::string message;  // why not, when !ok
  double offset_s = 0.;
  double correlation = 0.;
  double runner_up_correlation = -1.;  // at least one frame interval away (-1: none)
  double runner_up_offset_s = 0.;
  double low_s = 0., high_s = 0.;  // offsets with correlation within 0.01 of the best
  int frames = 0;
};
OffsetEstimate EstimateClockOffset(const std::vector<LoadSample>& samples,
                                   const std::vector<FrameSignal>& frames);

std::vector<FrameLoad> JoinFrames(const std::vector<LoadSample>& samples, double offset_s,
                                  const std::vector<FrameTime>& frames, double height_mm);

}  // namespace tubescope
