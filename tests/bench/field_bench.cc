// `tubescope_field_bench`: the displacement and strain fields of `tubescope process` (every pair,
// the stagger correction applied, the specimen frame of the reference frame) against the
// simulator's truth for each material point: per frame the points followed, the displacement
// error per component (RMS), the hoop and axial strain error (RMS, max) against the bar
// (200 microstrain + 3 % of the true RMS, RMS over points) at the default strain window and at
// other windows recomputed from the same points, per pair, and the time the fields took beside
// the frames' own. Material truth: the subset centre's material point on the reference frame's
// specimen (the left camera's pixel), its displacement and Green strain at each frame.
//
//   tubescope_field_bench [--preset default] [--seed 1] [--frames 0] [--calibration true]
//                         [--windows 15,20,30] [--dir D]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include <fmt/core.h>

#include "acquisition/sim/material_truth.h"
#include "acquisition/sim/sim_rig.h"
#include "analysis/fields/field_tracker.h"
#include "analysis/fields/frame_field.h"
#include "analysis/fields/noise_floor.h"
#include "analysis/fields/pair_bias.h"
#include "analysis/fields/virtual_extensometer.h"
#include "analysis/fields/virtual_gauge.h"
#include "analysis/processing/field_processing.h"
#include "analysis/processing/record_processing.h"
#include "analysis/results/field_store.h"
#include "analysis/results/result_store.h"
#include "analysis/surface/specimen_frame.h"
#include "core/database/load_history_store.h"
#include "core/database/run_store.h"
#include "core/util/version.h"
#include "tests/bench/bench_record.h"
#include "tests/bench/shape_from_tracks.h"

namespace {

using namespace tubescope;
namespace fs = std::filesystem;

double Rms(const std::vector<double>& v) {
  double s = 0.;
  for (double x : v) s += x * x;
  return v.empty() ? NAN : std::sqrt(s / v.size());
}

// The q-quantile of |v|.
double AbsQuantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  for (double& x : v) x = std::abs(x);
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

double MaxAbs(const std::vector<double>& v) {
  double m = 0.;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// A field point's material coordinates on the simulated specimen at the reference frame.
struct Truth {
  bool ok = false;
  double theta = 0., h = 0.;
};

std::vector<Truth> MaterialOf(const FrameField& ref, const sim::SimRig& rig, int frame, int r) {
  const sim::Specimen s0 = rig.SpecimenAt(frame);
  std::vector<Truth> out(ref.points.size());
  for (std::size_t i = 0; i < ref.points.size(); ++i) {
    const FieldPoint& p = ref.points[i];
    const auto& cam = rig.cameras().at(static_cast<std::size_t>(2 * p.pair));
    const auto m = sim::SeenMaterialPoint(cam, s0, {p.left_x_px, p.left_y_px}, r, 89.);
    if (m) out[i] = {true, m->theta, m->h};
  }
  return out;
}

struct Errors {
  std::vector<double> u[3], hoop, axial, true_hoop, true_axial;
  std::vector<const FieldPoint*> strain_points;  // the points of `hoop` and `axial`
  std::vector<std::array<double, 3>> strain_u;   // their displacement errors
  int followed = 0, points = 0;
};

// One frame's errors, pair `pair` (-1: all pairs).
Errors FrameErrors(const FrameField& f, const std::vector<Truth>& truth, const sim::SimRig& rig,
                   int ref_frame, const Eigen::Matrix3d& R, int pair) {
  const sim::Specimen s0 = rig.SpecimenAt(ref_frame), st = rig.SpecimenAt(f.frame);
  Errors e;
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const FieldPoint& p = f.points[i];
    if ((pair >= 0 && p.pair != pair) || !truth[i].ok || !std::isfinite(p.x_ref)) continue;
    ++e.points;
    if (!p.followed()) continue;
    ++e.followed;
    const Eigen::Vector3d d = R * sim::MaterialDisplacement(s0, st, truth[i].theta, truth[i].h);
    const Eigen::Vector3d radial = Eigen::Vector3d(p.x_ref, 0., p.z_ref).normalized();
    const Eigen::Vector3d hoop = radial.cross(Eigen::Vector3d::UnitY());
    e.u[0].push_back(p.u_radial_mm - d.dot(radial));
    e.u[1].push_back(p.u_tangential_mm - d.dot(hoop));
    e.u[2].push_back(p.u_axial_mm - d.y());
    if (!p.has_strain()) continue;
    e.strain_u.push_back({e.u[0].back(), e.u[1].back(), e.u[2].back()});
    const sim::SurfaceStrain t = sim::MaterialStrain(s0, st, truth[i].theta, truth[i].h);
    e.hoop.push_back(p.e_hoop - t.e_hoop);
    e.axial.push_back(p.e_axial - t.e_axial);
    e.true_hoop.push_back(t.e_hoop);
    e.true_axial.push_back(t.e_axial);
    e.strain_points.push_back(&p);
  }
  return e;
}

bool PrintErrors(const char* label, const Errors& e) {
  const double bar_h = 200e-6 + 0.03 * Rms(e.true_hoop), bar_a = 200e-6 + 0.03 * Rms(e.true_axial);
  const bool strain_ok = !(Rms(e.hoop) > bar_h) && !(Rms(e.axial) > bar_a);
  const bool disp_ok = !(Rms(e.u[0]) > 0.05 || Rms(e.u[1]) > 0.05 || Rms(e.u[2]) > 0.05);
  std::printf(
      "  %-6s %5d/%5d %5zu | %7.4f %7.4f %7.4f | hoop %6.0f (p50 %5.0f p95 %5.0f max %6.0f, bar "
      "%5.0f) "
      "axial %6.0f (p50 %5.0f max %6.0f, bar %5.0f) true hoop RMS %6.0f | %s\n",
      label, e.followed, e.points, e.hoop.size(), Rms(e.u[0]), Rms(e.u[1]), Rms(e.u[2]),
      1e6 * Rms(e.hoop), 1e6 * AbsQuantile(e.hoop, 0.5), 1e6 * AbsQuantile(e.hoop, 0.95),
      1e6 * MaxAbs(e.hoop), 1e6 * bar_h, 1e6 * Rms(e.axial), 1e6 * AbsQuantile(e.axial, 0.5),
      1e6 * MaxAbs(e.axial), 1e6 * bar_a, 1e6 * Rms(e.true_hoop),
      strain_ok && disp_ok ? "met" : "NOT MET");
  return strain_ok && disp_ok;
}

// Per strain point: pair, height, angle, the errors and the true values (CSV).
void Dump(const std::string& file, const Errors& e) {
  std::FILE* out = std::fopen(file.c_str(), "w");
  if (!out) throw std::runtime_error(file + ": cannot write");
  std::fprintf(out,
               "pair,height_mm,angle_deg,e_hoop_error,e_axial_error,true_hoop,true_axial,"
               "u_radial_error_mm,u_tangential_error_mm,u_axial_error_mm,sigma_u_tangential_mm,"
               "sigma_u_axial_mm,sigma_e_hoop,sigma_e_axial,sigma_u_radial_mm\n");
  for (std::size_t i = 0; i < e.hoop.size(); ++i) {
    const FieldPoint& p = *e.strain_points[i];
    std::fprintf(out, "%d,%.2f,%.2f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
                 p.pair, p.y_ref, p.angle_deg, e.hoop[i], e.axial[i], e.true_hoop[i],
                 e.true_axial[i], e.strain_u[i][0], e.strain_u[i][1], e.strain_u[i][2],
                 p.sigma_u_tangential_mm, p.sigma_u_axial_mm, p.sigma_e_hoop, p.sigma_e_axial,
                 p.sigma_u_radial_mm);
  }
  std::fclose(out);
}

// The field's strains recomputed at another window from the same points.
FrameField AtWindow(FrameField f, double window) {
  StrainOptions o;
  o.window_mm = window;
  return StrainsAt(std::move(f), o);
}

Eigen::Matrix3d ReferenceRotation(const TestRecord& record, Database& db, int frame) {
  for (const CylinderRow& c : ResultStore(db).Cylinders(frame)) {
    if (c.method != Method::kCorrected) continue;
    return MakeFieldReference(frame, c, record.rig()).specimen.T_specimen_world.linear();
  }
  throw std::runtime_error("no corrected cylinder in the reference frame");
}

// The true engineering strain of the material line of length L (mm) centred at material point
// (theta, h), along the hoop or the axis: its length at `st` over its length at `s0`, minus 1
// (a polyline of 40 segments).
double TrueLineStrain(const sim::Specimen& s0, const sim::Specimen& st, double theta, double h,
                      bool hoop, double L) {
  double before = 0., after = 0.;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), p1 = Eigen::Vector3d::Zero();
  for (int k = 0; k <= 40; ++k) {
    const double f = (k / 40. - 0.5) * L;
    const double th = hoop ? theta + f / s0.radius_mm : theta, hh = hoop ? h : h + f;
    const Eigen::Vector3d q0 = s0.SurfacePoint(th, hh);
    const Eigen::Vector3d q1 = q0 + sim::MaterialDisplacement(s0, st, th, hh);
    if (k > 0) before += (q0 - p0).norm(), after += (q1 - p1).norm();
    p0 = q0, p1 = q1;
  }
  return after / before - 1.;
}

// Virtual gauges centred at every 25th point with a strain (hoop and axial, 20 and 40 mm)
// against their material lines' truth: per kind, how many read a value, the error's RMS and
// largest, the share within 200 microstrain + 3 % of the truth, the z-score RMS. Whether every
// gauge with a value met its bar.
bool PrintGaugeErrors(const FrameField& f, const std::vector<Truth>& truth, const sim::SimRig& rig,
                      int ref_frame) {
  const sim::Specimen s0 = rig.SpecimenAt(ref_frame), st = rig.SpecimenAt(f.frame);
  bool all_met = true;
  for (const bool hoop : {true, false}) {
    for (const double L : {20., 40.}) {
      std::vector<double> err, z;
      int asked = 0, within = 0;
      for (std::size_t i = 0; i < f.points.size(); i += 25) {
        const FieldPoint& p = f.points[i];
        if (!truth[i].ok || !p.has_strain()) continue;
        ++asked;
        const GaugeSpec g{"g", p.y_ref, p.angle_deg,
                          hoop ? GaugeDirection::kHoop : GaugeDirection::kAxial, L};
        const GaugeReading r = ReadGauge(g, f);
        if (!r.strain) continue;
        const double t = TrueLineStrain(s0, st, truth[i].theta, truth[i].h, hoop, L);
        err.push_back(*r.strain - t);
        z.push_back(r.sigma > 0. ? err.back() / r.sigma : 0.);
        if (std::abs(err.back()) <= 200e-6 + 0.03 * std::abs(t)) ++within;
      }
      all_met &= within == static_cast<int>(err.size());
      std::printf(
          "  gauge %s %2.0fmm  %3zu/%3d read | error RMS %5.0f max %6.0f | within bar "
          "%3d/%3zu | z RMS %4.2f\n",
          hoop ? "hoop " : "axial", L, err.size(), asked, 1e6 * Rms(err), 1e6 * MaxAbs(err), within,
          err.size(), Rms(z));
    }
  }
  return all_met;
}

// The true change of distance (mm) between material points (theta, h) and (theta, h + L).
double TrueGeneratorChange(const sim::Specimen& s0, const sim::Specimen& st, double theta, double h,
                           double L) {
  const Eigen::Vector3d a0 = s0.SurfacePoint(theta, h), b0 = s0.SurfacePoint(theta, h + L);
  const Eigen::Vector3d a1 = a0 + sim::MaterialDisplacement(s0, st, theta, h),
                        b1 = b0 + sim::MaterialDisplacement(s0, st, theta, h + L);
  return (b1 - a1).norm() - (b0 - a0).norm();
}

// Virtual extensometers along the generator from every 25th point with a strain, 50 and 100 mm
// up, against their material points' truth: how many read a value, the error's RMS and
// largest, the share within 0.01 mm, the z-score RMS. (The upper end's material point is taken
// 50 or 100 mm up the simulator's axis from the lower's: the specimen frame's axis is the fitted
// one, a few hundredths of a degree off, which moves the end by well under the grid step.)
void PrintExtensometerErrors(const FrameField& f, const std::vector<Truth>& truth,
                             const sim::SimRig& rig, int ref_frame) {
  const sim::Specimen s0 = rig.SpecimenAt(ref_frame), st = rig.SpecimenAt(f.frame);
  for (const double L : {50., 100.}) {
    std::vector<double> err, z;
    int asked = 0, within = 0;
    for (std::size_t i = 0; i < f.points.size(); i += 25) {
      const FieldPoint& p = f.points[i];
      if (!truth[i].ok || !p.has_strain()) continue;
      ++asked;
      const ExtensometerSpec e{"e", p.y_ref, p.angle_deg, p.y_ref + L, p.angle_deg};
      const ExtensometerReading r = ReadExtensometer(e, f);
      if (!r.change_mm) continue;
      err.push_back(*r.change_mm - TrueGeneratorChange(s0, st, truth[i].theta, truth[i].h, L));
      z.push_back(r.sigma_mm > 0. ? err.back() / r.sigma_mm : 0.);
      if (std::abs(err.back()) <= 0.01) ++within;
    }
    std::printf(
        "  extensometer %3.0fmm %3zu/%3d read | error RMS %.4f max %.4f mm | within 0.01 mm "
        "%3d/%3zu | z RMS %4.2f\n",
        L, err.size(), asked, Rms(err), MaxAbs(err), within, err.size(), Rms(z));
  }
}

// The bias between the pairs where their points overlap (the measurement report's table), per
// pair against each earlier one: the true surfaces coincide, so after the stagger correction it
// is the measurement's own disagreement (truth 0); before, the correction taken back out.
void PrintPairBias(const FrameField& f, const TestRecord& record, Database& db,
                   const Eigen::Matrix3d& R) {
  std::vector<std::string> ids;
  for (const StereoPair& p : record.rig().pairs) ids.push_back(p.id);
  const PairShifts estimated = EstimatedShifts(ResultStore(db).FrameStagger(f.frame));
  for (const PairBiasRow& r :
       MeasurePairBias(f, ids, AppliedShiftsSpecimen(f, ids, R, estimated))) {
    std::printf(
        "  pair bias %s on %s %5d points | after %+.4f mm (sd %.4f; truth 0) | before %+.4f mm\n",
        r.pair.c_str(), r.other.c_str(), r.points, r.after_mm, r.after_sd_mm, r.before_mm);
  }
}

// Every frame's rows: all pairs, each pair, the other windows; whether every frame met the bars.
bool PrintFrames(const TestRecord& record, Database& db, const sim::SimRig& rig,
                 const std::vector<Truth>& truth, int ref, const Eigen::Matrix3d& R,
                 const std::vector<double>& windows, int dump_frame, const std::string& dump,
                 bool gauges) {
  bool all_met = true;
  for (const FieldFrameRow& row : FieldStore(db).Frames()) {
    const FrameField f = ReadFieldFile(record.ResultPath(row.path));
    std::printf("%5d  reference updates %d, re-anchored %d, subsets from frame", f.frame,
                f.reference_updates, f.reanchors);
    for (const CameraFieldStats& c : f.cameras)
      std::printf(" %s:%d", c.camera.c_str(), c.reference_frame);
    std::printf("\n");
    const Errors all = FrameErrors(f, truth, rig, ref, R, -1);
    all_met &= PrintErrors("all", all);
    if (gauges) PrintGaugeErrors(f, truth, rig, ref);
    if (gauges) PrintExtensometerErrors(f, truth, rig, ref);
    PrintPairBias(f, record, db, R);
    if (f.frame == dump_frame && !dump.empty()) Dump(dump, all);
    for (int p = 0; p < static_cast<int>(record.rig().pairs.size()); ++p) {
      PrintErrors(record.rig().pairs[static_cast<std::size_t>(p)].id.c_str(),
                  FrameErrors(f, truth, rig, ref, R, p));
    }
    for (double w : windows) {
      const std::string label = fmt::format("{:.0f}mm", w);
      PrintErrors(label.c_str(), FrameErrors(AtWindow(f, w), truth, rig, ref, R, -1));
    }
  }
  return all_met;
}

// The field options a run of the bench may change.
void AddFieldOptions(CLI::App& cli, FieldOptions& fo) {
  cli.add_option("--max-incidence", fo.max_incidence_deg, "Points' largest view angle (deg)")
      ->capture_default_str();
  cli.add_option("--grid-px", fo.grid_step_px, "Grid step (px)")->capture_default_str();
  cli.add_option("--update-lost", fo.update_lost_fraction, "Reference update's lost share")
      ->capture_default_str();
  cli.add_option("--subset-radius", fo.track.subset_radius, "Subset radius (px)")
      ->capture_default_str();
  cli.add_option("--max-residual-ratio", fo.track.max_residual_ratio,
                 "A match's largest residual over the noise's (0: none)");
  cli.add_option("--prefilter", fo.track.prefilter_sigma_px, "Images' Gaussian prefilter (px)")
      ->capture_default_str();
  cli.add_option("--min-zncc", fo.track.min_zncc, "A match's lowest ZNCC")->capture_default_str();
  cli.add_option("--reanchor-load", fo.reanchor_load_fraction, "Zero load's share of the largest")
      ->capture_default_str();
  cli.add_option("--window", fo.strain.window_mm, "Strain window (mm)")->capture_default_str();
  cli.add_option("--max-offcentre", fo.strain.max_offcentre, "Strain window's off-centre limit")
      ->capture_default_str();
  cli.add_option("--max-inflation", fo.strain.max_inflation, "Strain fit's variance limit")
      ->capture_default_str();
  cli.add_option("--stagger-hold", fo.stagger_hold_mm,
                 "Hold a pair's stagger shift while the frames' estimates stay within this (mm; "
                 "0: each frame's own)");
  cli.add_option("--widen-misfit", fo.strain.widen_by_misfit,
                 "Strain sigmas widened by the fit's misfit (0 / 1)")
      ->capture_default_str();
  cli.add_option("--quadratic", fo.strain.quadratic, "Strain fit's quadratic terms (0 / 1)")
      ->capture_default_str();
  cli.add_option("--cubic-window", fo.strain.cubic_window_mm, "Third order's window (mm; 0 none)");
  cli.add_option("--smoothing-window", fo.smoothing_window_mm,
                 "Subsets' smoothing undone over (mm; 0 not)");
  cli.add_option("--sigma-target", fo.strain.sigma_target,
                 "Strain sigma a window grows to (0 none)");
  cli.add_option("--min-window-px", fo.min_window_px, "Windows' least span (px; 0: mm as given)");
  cli.add_option("--max-window", fo.strain.max_window_mm, "Largest grown window (mm)");
  cli.add_option("--grow-consistency", fo.strain.grow_consistency,
                 "Grown window's agreement (sigmas)");
  cli.add_option("--linear-fallback", fo.strain.linear_fallback, "Linear where ill-posed (0/1)")
      ->capture_default_str();
}

// What a run of the bench prints and imports beside the fields' errors.
struct BenchOutputs {
  bool load_history = true;  // the zero-load frames re-anchor a pair whose reference moved
  int dump_frame = -1;
  std::string dump_file;
  bool gauges = true;
  bool shape = false;
  int shape_neighbours = 6;
};

void AddOutputOptions(CLI::App& cli, BenchOutputs& o) {
  cli.add_option("--load-history", o.load_history, "Import the controller log (0 / 1)")
      ->capture_default_str();
  cli.add_option("--dump-frame", o.dump_frame, "Write this frame's per-point strain errors...");
  cli.add_option("--dump", o.dump_file, "...to this CSV");
  cli.add_option("--gauges", o.gauges, "Virtual gauges against their lines' truth (0 / 1)");
  cli.add_option("--shape", o.shape,
                 "Also the shape from the reference's stereo cloud moved by the tracks (0 / 1)");
  cli.add_option("--shape-neighbours", o.shape_neighbours, "... followed points per interpolation")
      ->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"The displacement and strain fields of `tubescope process` against the truth"};
  std::string preset = "default", dir, calibration = "true";
  std::uint64_t seed = 1;
  int frames = 0;
  std::vector<double> windows{15., 30.};
  cli.add_option("--preset", preset, "Simulator preset")->capture_default_str();
  cli.add_option("--seed", seed, "Preset seed")->capture_default_str();
  cli.add_option("--frames", frames, "Frames (0: the preset's)")->capture_default_str();
  cli.add_option("--calibration", calibration, "true or calibrated")->capture_default_str();
  cli.add_option("--windows", windows, "Other strain windows to compare (mm)")->delimiter(',');
  cli.add_option("--dir", dir, "Where the record is rendered once (default under /tmp)");
  FieldOptions fo;
  AddFieldOptions(cli, fo);
  BenchOutputs out;
  AddOutputOptions(cli, out);
  int calibration_draws = 0;
  cli.add_option("--calibration-draws", calibration_draws,
                 "Calibrations drawn per frame (the displacement sigma's calibration part)")
      ->capture_default_str();
  CLI11_PARSE(cli, argc, argv);
  try {
    const sim::SimConfig config = sim::Preset(preset, seed, frames);
    if (dir.empty())
      dir = fmt::format("/tmp/tubescope-bench/fields-{}-{}-{}", preset, seed, config.frames);
    bench::RenderOnce(config, dir);
    const fs::path results = fs::path(dir) / ("results-" + calibration);
    fs::remove_all(results);
    const TestRecord record = TestRecord::Open(fs::path(dir) / "record", results);
    record.PrepareResults();
    auto db = Database::Open(record.database_path());
    bench::CalibrateForBench(record, *db, calibration, fs::path(dir) / "truth");
    ProcessOptions po;
    // Calibration draws cost the frame's fits again per draw; they give the displacements' sigma
    // its calibration part (with a calibration that has a covariance: `calibrated`).
    po.pipeline.uncertainty.samples = calibration_draws;
    po.fields = fo;
    po.save_clouds = out.shape;  // the reference frame's stereo clouds, moved by the tracks
    const auto run_id = RunStore(*db).BeginRun({"process", SoftwareVersion(), OptionsJson(po)});
    const ProcessSummary ps = ProcessRecord(record, *db, run_id, po);
    if (out.load_history) {  // the zero-load frames re-anchor a pair whose reference moved
      StoredLoadHistory h;
      h.history = ReadControllerLog(fs::path(dir) / "truth" / "controller_log.csv");
      h.offset_s = config.controller_offset_s;
      LoadHistoryStore(*db).Replace(h, run_id);
    }
    const FieldSummary fs_ = ProcessFields(record, *db, run_id, po);
    RunStore(*db).FinishRun(run_id, RunStatus::kFinished);
    std::printf("%s seed %llu, %d frames, calibration %s\n", preset.c_str(),
                static_cast<unsigned long long>(seed), config.frames, calibration.c_str());
    std::fputs(FieldReport(fs_).c_str(), stdout);
    if (!fs_.ran) return 1;
    double frame_s = 0.;
    for (const StageTiming& t : ps.mean_timings) {
      if (t.stage == "frame_total") frame_s = t.seconds;
    }
    std::printf("time per frame: frame pipeline %.2f s, fields %.2f s (%.0f %% of it)\n", frame_s,
                fs_.seconds_per_frame, 100. * fs_.seconds_per_frame / std::max(frame_s, 1e-9));
    const FrameField ref = ReadFieldFile(results / FieldPath(fs_.reference_frame));
    const std::vector<Truth> truth =
        MaterialOf(ref, sim::SimRig(config), fs_.reference_frame, po.fields.track.subset_radius);
    const Eigen::Matrix3d R = ReferenceRotation(record, *db, fs_.reference_frame);
    std::printf("%5s %-6s %11s | %-23s | strain error RMS microstrain at %.0f mm\n", "frame",
                "pairs", "followed", "u error RMS mm (r t a)", po.fields.strain.window_mm);
    const bool all_met = PrintFrames(record, *db, sim::SimRig(config), truth, fs_.reference_frame,
                                     R, windows, out.dump_frame, out.dump_file, out.gauges);
    std::printf("\nevery frame within the bars at the default window: %s\n",
                all_met ? "met" : "NOT MET");
    if (out.shape)
      bench::PrintShapeFromTracks(record, *db, sim::SimRig(config), fs::path(dir) / "truth",
                                  po.pipeline, out.shape_neighbours);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tubescope_field_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
