// `tubescope_uncertainty_bench`: the sigmas' validation. Simulated records with different seeds
// and presets are rendered, calibrated from their own views and processed; every corrected
// diameter (mesh estimator, the export's diameter_mm) is compared with the simulator's truth
// in units of its sigma, and every estimated shift likewise. Prints the coverage table
// (|error| <= 1 and 2 sigma), the median sigma, which part of the budget dominates, and a
// histogram of error / sigma; --csv writes every diameter's row.
//
//   tubescope_uncertainty_bench [--records 20] [--presets default,disturbed,...] [--frames 3]
//                               [--seed 100] [--samples 12] [--draw-stride 1] [--dir DIR]
//                               [--csv FILE] [--check]
//
// --check: exit 1 unless the bars hold (2-sigma coverage of the diameters and of the
// shifts in [90, 98] %, median sigma on the default preset <= 0.15 mm).
#include <CLI/CLI.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <fmt/core.h>

#include "acquisition/sim/sim_rig.h"
#include "analysis/monitoring/metrics.h"
#include "analysis/processing/record_processing.h"
#include "analysis/results/result_store.h"
#include "analysis/uncertainty/uncertainty.h"
#include "app/mode_option.h"
#include "calibration/calibration.h"
#include "calibration/calibration_covariance.h"
#include "core/database/run_store.h"
#include "core/util/memory.h"
#include "core/util/version.h"
#include "tests/bench/bench_record.h"

namespace fs = std::filesystem;
using namespace tubescope;

namespace {

struct Row {
  std::string preset;
  std::uint64_t seed = 0;
  int frame = 0;
  double height = 0., error = 0.;
  SigmaBudget sigma;
};

struct ShiftRow {
  std::string preset;
  double error_x = 0., error_z = 0., sigma_x = 0., sigma_z = 0.;
};

struct Coverage {
  int n = 0, in1 = 0, in2 = 0;
  std::vector<double> sigma, abs_error;
  std::map<std::string, int> dominant;
  void Add(double error, double sigma_mm, const std::string& dominant_part = "") {
    ++n;
    in1 += std::abs(error) <= sigma_mm;
    in2 += std::abs(error) <= 2. * sigma_mm;
    sigma.push_back(sigma_mm);
    abs_error.push_back(std::abs(error));
    if (!dominant_part.empty()) ++dominant[dominant_part];
  }
  double Percent(int k) const { return n ? 100. * k / n : 0.; }
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0.;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Is the covariance itself right on this record? Each pair's calibration error against the
// simulator's truth in units of its covariance (chi^2 with 24 degrees of freedom: mean 24,
// 99.9 % 51.2), and the left camera's world position error.
void PrintCalibrationErrors(const Calibration& own, const Calibration& truth) {
  for (const PairCalibration& p : own.pairs) {
    const PairCalibration* t = truth.Pair(p.id);
    if (!t || p.covariance.empty()) continue;
    const CameraCalibration &l = *own.Camera(p.left), &r = *own.Camera(p.right);
    const CameraCalibration &tl = *truth.Camera(p.left), &tr = *truth.Camera(p.right);
    const Eigen::VectorXd e = PairParameters(l.K, l.dist, r.K, r.dist, p.T_right_left) -
                              PairParameters(tl.K, tl.dist, tr.K, tr.dist, t->T_right_left);
    Eigen::MatrixXd c;
    cv::cv2eigen(p.covariance, c);
    const double d2 = e.dot(c.ldlt().solve(e));
    const Eigen::Vector3d dw = l.T_world_cam.translation() - tl.T_world_cam.translation();
    std::printf(
        "  pair %s: calibration error %.1f in units of its covariance (chi2_24), left "
        "camera's world position off by %.3f mm\n",
        p.id.c_str(), d2, dw.norm());
  }
}

// Is the world frame's part right? Pair B's left camera in pair A's left camera frame (what
// the diameters see after the stagger's translation): its error against the truth, and the
// spread the calibration draws give it (200 draws), rotation (mrad) and position (mm).
void PrintRelativePoseErrors(const Calibration& own, const Calibration& truth, const Rig& rig) {
  if (rig.pairs.size() < 2) return;
  const std::string a = rig.pairs[0].id, b = rig.pairs[1].id;
  const auto left = [](const Calibration& c, const std::string& p) {
    return c.Camera(c.Pair(p)->left)->T_world_cam;
  };
  const auto relative = [](const Eigen::Isometry3d& wa, const Eigen::Isometry3d& wb) {
    return Eigen::Isometry3d(wa.inverse() * wb);
  };
  const auto angle = [](const Eigen::Isometry3d& x, const Eigen::Isometry3d& y) {
    return 1e3 * Eigen::AngleAxisd(x.linear().transpose() * y.linear()).angle();
  };
  const Eigen::Isometry3d t = relative(left(truth, a), left(truth, b));
  const Eigen::Isometry3d e = relative(left(own, a), left(own, b));
  CalibrationSampler sampler(own, rig);
  if (sampler.pairs().size() < 2) return;
  const Eigen::Isometry3d n = relative(sampler.WorldFromLeft(a, {}), sampler.WorldFromLeft(b, {}));
  std::mt19937_64 rng(5);
  double rot2 = 0., pos2 = 0.;
  const int draws = 200;
  for (int k = 0; k < draws; ++k) {
    const CalibrationSampler::Drawn d = sampler.DrawCalibration(rng);
    const Eigen::Isometry3d x = relative(sampler.WorldFromLeft(a, d), sampler.WorldFromLeft(b, d));
    rot2 += std::pow(angle(x, n), 2);
    pos2 += (x.translation() - n.translation()).squaredNorm();
  }
  std::printf(
      "  pair %s in pair %s's frame: off by %.3f mrad / %.3f mm, the draws' RMS %.3f "
      "mrad / %.3f mm\n",
      b.c_str(), a.c_str(), angle(e, t), (e.translation() - t.translation()).norm(),
      std::sqrt(rot2 / draws), std::sqrt(pos2 / draws));
}

// One record: rendered (cached), calibrated, processed; its rows appended.
// `po`: the processing options (jobs, draws, fit weights, stagger clusters).
void RunRecord(const std::string& preset, std::uint64_t seed, int frames, const ProcessOptions& po,
               const fs::path& dir, std::vector<Row>& rows, std::vector<ShiftRow>& shifts) {
  const sim::SimConfig config = sim::Preset(preset, seed, frames);
  bench::RenderOnce(config, dir);
  const fs::path results = dir / "results";
  fs::remove_all(results);
  const TestRecord record = TestRecord::Open(dir / "record", results);
  record.PrepareResults();
  auto store = Database::Open(record.database_path());
  bench::CalibrateForBench(record, *store, "calibrated", dir / "truth");
  const auto run_id = RunStore(*store).BeginRun({"process", SoftwareVersion(), OptionsJson(po)});
  const ProcessSummary s = ProcessRecord(record, *store, run_id, po);
  RunStore(*store).FinishRun(run_id, RunStatus::kFinished);
  for (const auto& [frame, reason] : s.failures)
    std::printf("  FAILED frame %d: %s\n", frame, reason.c_str());

  const Calibration own = Calibration::Load(record.calibration_yaml_path());
  const Calibration exact = Calibration::Load(dir / "truth" / "calibration.yaml");
  PrintCalibrationErrors(own, exact);
  PrintRelativePoseErrors(own, exact, record.rig());
  const auto truth = ReadDiameterCsv(dir / "truth" / "diameters.csv");
  std::map<int, double> times;
  for (const FrameRow& f : RunStore(*store).Frames()) times[f.frame] = f.timestamp_s;
  const ResultStore results_store(*store);
  for (const Measurement& m : results_store.Measurements()) {
    if (m.method != Method::kCorrected || m.estimator != Estimator::kMesh || !m.sigma) continue;
    const auto ref = ReferenceAt(truth, times[m.frame], m.height_mm);
    if (!ref) continue;
    rows.push_back({preset, seed, m.frame, m.height_mm, m.diameter_mm - *ref, *m.sigma});
  }
  const sim::SimRig rig(config);
  const std::string moved = rig.rig().cameras[rig.rig().pairs[1].left].id;
  for (const auto& [frame, t] : times) {
    const auto st = results_store.FrameStagger(frame);
    if (st.empty() || !st.front().sigma_px_mm || !st.front().sigma_pz_mm) continue;
    const Eigen::Vector3d truth_shift = rig.ShiftAt(frame, moved);
    shifts.push_back({preset, st.front().px_mm - truth_shift.x(),
                      st.front().pz_mm - truth_shift.z(), *st.front().sigma_px_mm,
                      *st.front().sigma_pz_mm});
  }
}

void PrintCoverage(const std::string& label, const Coverage& c) {
  std::string dominant;
  for (const auto& [part, k] : c.dominant)
    dominant += fmt::format("{} {:.0f}% ", part, c.Percent(k));
  std::printf("%-16s %6d %8.1f %8.1f %10.4f %10.4f  %s\n", label.c_str(), c.n, c.Percent(c.in1),
              c.Percent(c.in2), Median(c.sigma), Median(c.abs_error), dominant.c_str());
}

// The diameters' coverage per record, per preset and over all; returns the overall.
Coverage PrintDiameterCoverage(const std::vector<Row>& rows,
                               std::map<std::string, Coverage>& by_preset) {
  Coverage all;
  std::map<std::string, Coverage> by_record;
  for (const Row& x : rows) {
    const double sigma = x.sigma.Total();
    by_preset[x.preset].Add(x.error, sigma, x.sigma.Dominant());
    all.Add(x.error, sigma, x.sigma.Dominant());
    by_record[fmt::format("{}-{}", x.preset, x.seed)].Add(x.error, sigma, x.sigma.Dominant());
  }
  std::printf("\n== corrected diameters (mesh) against the truth ==\n");
  std::printf("%-16s %6s %8s %8s %10s %10s  %s\n", "preset", "n", "<=1s %", "<=2s %", "median s",
              "median |e|", "dominant part");
  for (const auto& [p, c] : by_record) PrintCoverage(p, c);
  std::printf("\n");
  for (const auto& [p, c] : by_preset) PrintCoverage(p, c);
  PrintCoverage("all", all);
  return all;
}

// The shifts' coverage (both components) per preset and over all; returns the overall.
Coverage PrintShiftCoverage(const std::vector<ShiftRow>& shifts) {
  Coverage shift_all;
  std::map<std::string, Coverage> shift_by_preset;
  for (const ShiftRow& s : shifts) {
    for (int k = 0; k < 2; ++k) {
      const double e = k ? s.error_z : s.error_x, sg = k ? s.sigma_z : s.sigma_x;
      shift_all.Add(e, sg);
      shift_by_preset[s.preset].Add(e, sg);
    }
  }
  std::printf("\n== shifts (x and z components) against the truth ==\n");
  std::printf("%-16s %6s %8s %8s %10s %10s\n", "preset", "n", "<=1s %", "<=2s %", "median s",
              "median |e|");
  for (const auto& [p, c] : shift_by_preset) PrintCoverage(p, c);
  PrintCoverage("all", shift_all);
  return shift_all;
}

// A histogram of error / sigma over every diameter, in bins of 0.5.
void PrintHistogram(const std::vector<Row>& rows, int n) {
  std::printf("\n== error / sigma, all diameters (bins of 0.5) ==\n");
  std::map<int, int> hist;
  for (const Row& x : rows) {
    const double z = x.error / std::max(1e-9, x.sigma.Total());
    ++hist[std::clamp(static_cast<int>(std::floor(z / 0.5)), -8, 7)];
  }
  for (int b = -8; b <= 7; ++b) {
    const int k = hist.count(b) ? hist[b] : 0;
    std::printf("%5.1f..%5.1f %6d %s\n", b * 0.5, (b + 1) * 0.5, k,
                std::string(static_cast<std::size_t>(n ? 60 * k / n : 0), '#').c_str());
  }
}

void WriteCsv(const std::string& csv, const std::vector<Row>& rows) {
  std::ofstream out(csv);
  out << "preset,seed,frame,height_mm,error_mm,sigma_mm,calibration_mm,matching_mm,"
         "stagger_mm,fit_mm\n";
  for (const Row& x : rows) {
    out << fmt::format("{},{},{},{:g},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f}\n", x.preset,
                       x.seed, x.frame, x.height, x.error, x.sigma.Total(), x.sigma.calibration_mm,
                       x.sigma.matching_mm, x.sigma.stagger_mm, x.sigma.fit_mm);
  }
}

// The bars: 2-sigma coverage of the diameters and of the shifts in [90, 98] %, and the median
// sigma on the default preset <= 0.15 mm (not measured, and not met, without its records).
bool PrintBars(const Coverage& all, const Coverage& shift_all,
               std::map<std::string, Coverage>& by_preset) {
  const double cov = all.Percent(all.in2), scov = shift_all.Percent(shift_all.in2);
  const bool has_default = by_preset.count("default") > 0;
  const double median_default = has_default ? Median(by_preset["default"].sigma) : 0.;
  const bool sigma_met = has_default && median_default <= 0.15;
  const bool ok = all.n > 0 && cov >= 90. && cov <= 98. && shift_all.n > 0 && scov >= 90. &&
                  scov <= 98. && sigma_met;
  const std::string sigma_bar = has_default ? fmt::format("{:.3f} mm (<= 0.15) {}", median_default,
                                                          sigma_met ? "met" : "NOT MET")
                                            : "not measured (no record of the default preset)";
  std::printf(
      "\nbars: diameter 2-sigma coverage %.1f %% (90-98) %s, shift %.1f %% (90-98) %s, "
      "median sigma (default) %s\n",
      cov, cov >= 90. && cov <= 98. ? "met" : "NOT MET", scov,
      scov >= 90. && scov <= 98. ? "met" : "NOT MET", sigma_bar.c_str());
  return ok;
}

struct BenchArgs {
  int records = 20, frames = 3, samples = 12, jobs = 2, draw_stride = 1;
  std::uint64_t seed = 100;
  std::string presets = "default,disturbed,small-tube,large-tube,circles-board";
  std::string dir = "/tmp/tubescope-uncertainty", csv;
  bool check = false;
  FitWeights fit_weights = PipelineOptions{}.fit_weights;
  int cluster_slices = StaggerOptions{}.covariance_cluster_slices;
};

void AddOptions(CLI::App& cli, BenchArgs& a) {
  cli.add_option("--records", a.records, "Records (presets in turn, one seed each)")
      ->capture_default_str();
  cli.add_option("--presets", a.presets, "Simulator presets, comma-separated")
      ->capture_default_str();
  cli.add_option("--frames", a.frames, "Frames per record")->capture_default_str();
  cli.add_option("--seed", a.seed, "Seed of the first record (then +1 each)")
      ->capture_default_str();
  cli.add_option("--samples", a.samples, "Calibration draws per frame")->capture_default_str();
  cli.add_option("--draw-stride", a.draw_stride, "Every Nth point moved by the draws")
      ->capture_default_str();
  cli.add_option("--jobs", a.jobs, "Frames at once")->capture_default_str();
  cli.add_option("--dir", a.dir, "Where the records are kept between runs")->capture_default_str();
  cli.add_option("--csv", a.csv, "Write every diameter's error and sigma budget here");
  app::AddModeOption(cli, "--fit-weights", a.fit_weights,
                     "Sigma weights: fits, stagger, all or none");
  cli.add_option("--stagger-cluster-slices", a.cluster_slices,
                 "The stagger covariance's clusters: each pair's arcs of this many slices")
      ->capture_default_str();
  cli.add_flag("--check", a.check, "Exit 1 when a bar of the sigmas' coverage is not met");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"The sigmas' validation: coverage of the diameters' and shifts' sigmas"};
  BenchArgs a;
  AddOptions(cli, a);
  CLI11_PARSE(cli, argc, argv);
  ProcessOptions po;
  po.jobs = a.jobs;
  po.pipeline.uncertainty.samples = a.samples;
  po.pipeline.uncertainty.draw_stride = a.draw_stride;
  po.pipeline.fit_weights = a.fit_weights;
  po.pipeline.stagger.covariance_cluster_slices = a.cluster_slices;
  KeepFreedMemoryForReuse();
  const std::vector<std::string> preset_list = Split(a.presets);
  if (preset_list.empty()) {
    std::fprintf(stderr, "--presets: no preset named\n");
    return 2;
  }
  std::vector<Row> rows;
  std::vector<ShiftRow> shifts;
  for (int r = 0; r < a.records; ++r) {
    const std::string& preset = preset_list[r % preset_list.size()];
    const std::uint64_t s = a.seed + static_cast<std::uint64_t>(r);
    std::printf("record %d/%d: %s, seed %llu\n", r + 1, a.records, preset.c_str(),
                static_cast<unsigned long long>(s));
    std::fflush(stdout);
    RunRecord(preset, s, a.frames, po,
              fs::path(a.dir) / fmt::format("{}-{}-{}", preset, s, a.frames), rows, shifts);
  }
  std::map<std::string, Coverage> by_preset;
  const Coverage all = PrintDiameterCoverage(rows, by_preset);
  const Coverage shift_all = PrintShiftCoverage(shifts);
  PrintHistogram(rows, all.n);
  if (!a.csv.empty()) WriteCsv(a.csv, rows);
  const bool ok = PrintBars(all, shift_all, by_preset);
  return a.check && !ok ? 1 : 0;
}
