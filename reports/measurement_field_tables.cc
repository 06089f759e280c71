// The measurement report's tables read from the fields: the noise floor and the pairs' bias.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "analysis/fields/noise_floor.h"
#include "analysis/fields/pair_bias.h"
#include "analysis/results/result_store.h"
#include "core/util/error.h"
#include "reports/field_frames.h"
#include "reports/measurement_tables.h"

namespace tubescope {
namespace {

std::string Micro(double v) { return std::isfinite(v) ? fmt::format("{:.0f}", 1e6 * v) : ""; }

std::vector<std::string> PairIds(const Rig& rig) {
  std::vector<std::string> ids;
  for (const StereoPair& p : rig.pairs) ids.push_back(p.id);
  return ids;
}

}  // namespace

ReportTable NoiseFloorTable(const TestRecord& record, Database& db,
                            const MeasurementReportInputs& in) {
  ReportTable t;
  t.name = "noise_floor";
  t.title = "Noise floor (measurement resolution)";
  t.columns = {"scope",      "frames",    "values",     "u_radial_mm", "u_tangential_mm",
               "u_axial_mm", "e_hoop_ue", "e_axial_ue", "e_shear_ue"};
  if (!in.stationary) {
    t.notes = {
        "Not measured: give the stationary shots taken before loading (--stationary A:B); "
        "`tubescope noise-floor` gives the same figures at other strain windows."};
    return t;
  }
  const auto [first, last] = *in.stationary;
  const FieldFrames frames(record, db);
  std::vector<FrameField> fields;
  for (const FieldFrameRef& f : frames.frames()) {
    if (f.frame >= first && f.frame <= last) fields.push_back(frames.Load(f));
  }
  if (static_cast<int>(fields.size()) != last - first + 1) {
    throw Error(fmt::format("{}: {} of the stationary frames {}-{} have a field",
                            record.root().string(), fields.size(), first, last));
  }
  const NoiseFloor n = MeasureNoiseFloor(fields, PairIds(record.rig()), {});
  for (const NoiseFloorRow& r : n.rows) {
    if (r.samples == 0) continue;
    t.rows.push_back({r.scope, std::to_string(r.frames), std::to_string(r.samples),
                      Fixed(r.u_radial_mm, 4), Fixed(r.u_tangential_mm, 4), Fixed(r.u_axial_mm, 4),
                      Micro(r.e_hoop), Micro(r.e_axial), Micro(r.e_shear)});
  }
  t.notes = {fmt::format(
      "The standard deviation about each frame's mean over frames {}-{} (the reference frame "
      "left out), points and frames pooled, at the run's own strain window (median {:.1f} mm); "
      "strain in microstrain.",
      first, last, n.stored_window_mm)};
  return t;
}

ReportTable CylinderAgreementTable(const TestRecord& record, Database& db) {
  ReportTable t;
  t.name = "pair_agreement";
  t.title = "The pairs' agreement on the fitted cylinder";
  t.columns = {"frame",
               "uncorrected_rms_mm",
               "corrected_rms_mm",
               "uncorrected_radius_mm",
               "corrected_radius_mm",
               "largest_shift_mm"};
  const ResultStore results(db);
  double sum[2] = {0., 0.};
  const FieldFrames frames(record, db);
  for (const FieldFrameRef& f : frames.frames()) {
    std::string cells[4];
    for (const CylinderRow& c : results.Cylinders(f.frame)) {
      const int k = c.method == Method::kCorrected ? 1 : 0;
      cells[k] = Fixed(c.rms_mm, 4);
      cells[2 + k] = Fixed(c.radius_mm, 3);
      sum[k] += c.rms_mm;
    }
    double shift = 0.;
    for (const Stagger& s : results.FrameStagger(f.frame)) {
      shift = std::max(shift, std::hypot(s.px_mm, s.pz_mm));
    }
    t.rows.push_back(
        {std::to_string(f.frame), cells[0], cells[1], cells[2], cells[3], Fixed(shift, 4)});
  }
  const double n = static_cast<double>(t.rows.size());
  t.notes = {fmt::format(
      "Every pair's points together about one fitted cylinder, before the stagger correction "
      "moves the pairs onto each other and after (RMS of the points' distances from it; mean over "
      "the frames {:.4f} mm before, {:.4f} mm after). The largest shift is the correction "
      "applied to a pair in that frame.",
      sum[0] / n, sum[1] / n)};
  return t;
}

ReportTable PairBiasTable(const TestRecord& record, Database& db, const Eigen::Matrix3d& R_sw) {
  ReportTable t;
  t.name = "pair_bias";
  t.title = "Bias between the pairs where they overlap";
  t.columns = {"frame", "pair", "against", "points", "before_mm", "after_mm", "after_sd_mm"};
  const std::vector<std::string> ids = PairIds(record.rig());
  const FieldFrames frames(record, db);
  const ResultStore results(db);
  double sum_before = 0., sum_after = 0.;
  int n = 0;
  for (const FieldFrameRef& f : frames.frames()) {
    const FrameField field = frames.Load(f);
    const auto shift =
        AppliedShiftsSpecimen(field, ids, R_sw, EstimatedShifts(results.FrameStagger(f.frame)));
    for (const PairBiasRow& r : MeasurePairBias(field, ids, shift)) {
      t.rows.push_back({std::to_string(r.frame), r.pair, r.other, std::to_string(r.points),
                        Fixed(r.before_mm, 4), Fixed(r.after_mm, 4), Fixed(r.after_sd_mm, 4)});
      sum_before += std::abs(r.before_mm), sum_after += std::abs(r.after_mm), ++n;
    }
  }
  if (n == 0) {
    t.notes = {
        "No pair's followed points lie beside another pair's: the pairs' views do not "
        "overlap on the tube, so their bias cannot be measured there."};
    return t;
  }
  t.notes = {fmt::format(
      "The mean distance from the reference axis of a pair's followed points minus that of the "
      "other pair's points within {:.0f} mm of them (the same material place), per frame: "
      "before takes each pair's stagger shift of the frame back out. Mean |bias| over the frames: "
      "{:.4f} mm before the stagger correction, {:.4f} mm after.",
      kPairBiasNeighbourMm, sum_before / n, sum_after / n)};
  return t;
}

}  // namespace tubescope
