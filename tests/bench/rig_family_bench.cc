// `tubescope_rig_family_bench`: accuracy and uncertainty on rigs drawn from the validation
// family (acquisition/sim/rig_family.h), one rig per seed: each is rendered (cached in DIR),
// calibrated from its own views and processed with the defaults; every corrected diameter
// (the export's diameter_mm: the mesh width, or the circle fit where the mesh does not reach
// the laser line; the `fit` column counts those) and every frame's shift is compared with the
// simulator's truth. Prints one row per rig and the pooled row, then the bars.
//
//   tubescope_rig_family_bench [--seeds 2000:2020] [--frames 6] [--jobs 2] [--samples 12]
//                              [--dir DIR] [--csv FILE] [--calibration calibrated|true]
//                              [--cell-mm 3] [--smooth-cells 2] [--stagger-arc 180]
//                              [--stagger-oval 1] [--list] [--check]
//
// --list prints each seed's rig without rendering; --calibration true processes with the
// simulator's exact calibration (no sigma: it has no covariance), to tell the calibration's
// part of an error from the reconstruction's. Columns: n diameters, their MAE, max and mean
// (signed), the worst shift error, the share within 1 and 2 sigma, the worst |error| / sigma,
// how many diameters are flagged for weak geometry and how many are the fit estimator's.
//
// Bars (per rig): diameter MAE <= 0.10 mm, max <= 0.40 mm, worst shift error <= 0.15 mm;
// pooled: 2-sigma coverage in [90, 98] %, no diameter beyond 4 sigma. --check: exit 1 unless
// all hold. Seeds 1000-1099 are the tuning family; the figures reported in the docs are from
// seeds 2000 and up, never tuned on (docs/testing.md).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <fmt/core.h>

#include "acquisition/sim/rig_family.h"
#include "acquisition/sim/sim_rig.h"
#include "analysis/monitoring/metrics.h"
#include "analysis/processing/record_processing.h"
#include "analysis/results/result_store.h"
#include "core/database/run_store.h"
#include "core/util/memory.h"
#include "core/util/version.h"
#include "tests/bench/bench_record.h"

namespace fs = std::filesystem;
using namespace tubescope;

namespace {

struct Diameter {
  int frame = 0;
  double height = 0., error = 0., sigma = 0.;
  bool weak = false;  // flagged for weak geometry
  bool fit = false;   // the fit estimator's (no mesh width at the section)
};

struct RigResult {
  std::uint64_t seed = 0;
  std::string summary, failure;
  std::vector<Diameter> diameters;
  std::vector<double> shift_errors;  // every frame's |estimated - true| (mm)
  int fits = 0;                      // diameters from the fit estimator
  double seconds = 0.;

  double Mae() const {
    double s = 0.;
    for (const Diameter& d : diameters) s += std::abs(d.error);
    return diameters.empty() ? 0. : s / diameters.size();
  }
  double Mean() const {
    double s = 0.;
    for (const Diameter& d : diameters) s += d.error;
    return diameters.empty() ? 0. : s / diameters.size();
  }
  int Weak() const {
    int n = 0;
    for (const Diameter& d : diameters) n += d.weak;
    return n;
  }
  double Max() const {
    double m = 0.;
    for (const Diameter& d : diameters) m = std::max(m, std::abs(d.error));
    return m;
  }
  double WorstShift() const {
    return shift_errors.empty() ? 0. : *std::max_element(shift_errors.begin(), shift_errors.end());
  }
  int Within(double k) const {
    int n = 0;
    for (const Diameter& d : diameters) n += d.sigma > 0. && std::abs(d.error) <= k * d.sigma;
    return n;
  }
  double WorstRatio() const {
    double r = 0.;
    for (const Diameter& d : diameters) r = std::max(r, d.sigma > 0. ? std::abs(d.error) / d.sigma : 1e9);
    return r;
  }
  bool Meets() const {
    return failure.empty() && !diameters.empty() && Mae() <= 0.10 && Max() <= 0.40 &&
           WorstShift() <= 0.15;
  }
};

// The rows of a processed drawn record: its corrected mesh diameters and its shifts.
void CollectRows(const sim::SimConfig& config, const fs::path& truth_dir, Database& db,
                 RigResult& r) {
  const auto truth = ReadDiameterCsv(truth_dir / "diameters.csv");
  std::map<int, double> times;
  for (const FrameRow& f : RunStore(db).Frames()) times[f.frame] = f.timestamp_s;
  const ResultStore store(db);
  // The export's diameter_mm: the mesh width, or the fit where the mesh gives none.
  std::map<std::pair<int, double>, Measurement> chosen;
  for (const Measurement& m : store.Measurements()) {
    if (m.method != Method::kCorrected) continue;
    const auto [it, fresh] = chosen.try_emplace({m.frame, m.height_mm}, m);
    if (!fresh && m.estimator == Estimator::kMesh) it->second = m;
  }
  for (const auto& [key, m] : chosen) {
    const auto ref = ReferenceAt(truth, times[m.frame], m.height_mm);
    if (!ref) continue;
    r.diameters.push_back({m.frame, m.height_mm, m.diameter_mm - *ref,
                           m.sigma ? m.sigma->Total() : 0., !m.flag.empty(),
                           m.estimator == Estimator::kFit});
    r.fits += m.estimator == Estimator::kFit;
  }
  const sim::SimRig rig(config);
  const std::string moved = rig.rig().cameras[rig.rig().pairs[1].left].id;
  for (const auto& [frame, t] : times) {
    const auto st = store.FrameStagger(frame);
    if (st.empty()) continue;
    const Eigen::Vector3d s = rig.ShiftAt(frame, moved);
    r.shift_errors.push_back(std::hypot(st.front().px_mm - s.x(), st.front().pz_mm - s.z()));
  }
}

// One drawn rig end to end; a failure anywhere is the rig's row, the others go on.
RigResult RunRig(std::uint64_t seed, int frames, const ProcessOptions& po, const fs::path& dir,
                 const std::string& calibration) {
  RigResult r;
  r.seed = seed;
  const sim::SimConfig config = sim::DrawnRig(seed, frames);
  r.summary = sim::DrawnRigSummary(config);
  try {
    bench::RenderOnce(config, dir);
    const fs::path results = dir / "results";
    fs::remove_all(results);
    const TestRecord record = TestRecord::Open(dir / "record", results);
    record.PrepareResults();
    auto db = Database::Open(record.database_path());
    bench::CalibrateForBench(record, *db, calibration, dir / "truth");
    const auto run_id = RunStore(*db).BeginRun({"process", SoftwareVersion(), OptionsJson(po)});
    const ProcessSummary s = ProcessRecord(record, *db, run_id, po);
    RunStore(*db).FinishRun(run_id, RunStatus::kFinished);
    r.seconds = s.seconds;
    for (const auto& [frame, reason] : s.failures) {
      r.failure += fmt::format("{}frame {}: {}", r.failure.empty() ? "" : "; ", frame, reason);
    }
    CollectRows(config, dir / "truth", *db, r);
  } catch (const std::exception& e) {
    r.failure = e.what();
  }
  return r;
}

void PrintRow(const RigResult& r) {
  if (!r.failure.empty() && r.diameters.empty()) {
    std::printf("%-6llu FAILED: %s\n       %s\n", static_cast<unsigned long long>(r.seed),
                r.failure.c_str(), r.summary.c_str());
    return;
  }
  const double n = std::max<std::size_t>(1, r.diameters.size());
  std::printf("%-6llu %4zu %8.3f %8.3f %+8.3f %9.3f %7.1f %7.1f %8.1f %5d %4d  %s%s\n       %s\n",
              static_cast<unsigned long long>(r.seed), r.diameters.size(), r.Mae(), r.Max(),
              r.Mean(), r.WorstShift(), 100. * r.Within(1.) / n, 100. * r.Within(2.) / n,
              r.WorstRatio(), r.Weak(), r.fits,
              r.Meets() ? "met" : "NOT MET", r.failure.empty() ? "" : (" (" + r.failure + ")").c_str(),
              r.summary.c_str());
}

// The pooled row and the bars; whether every bar holds.
bool PrintPooled(const std::vector<RigResult>& rigs) {
  RigResult all;
  int met = 0;
  for (const RigResult& r : rigs) {
    all.diameters.insert(all.diameters.end(), r.diameters.begin(), r.diameters.end());
    all.shift_errors.insert(all.shift_errors.end(), r.shift_errors.begin(), r.shift_errors.end());
    all.fits += r.fits;
    met += r.Meets();
  }
  const double n = std::max<std::size_t>(1, all.diameters.size());
  const double in2 = 100. * all.Within(2.) / n;
  std::printf("%-6s %4zu %8.3f %8.3f %+8.3f %9.3f %7.1f %7.1f %8.1f %5d %4d\n", "all",
              all.diameters.size(), all.Mae(), all.Max(), all.Mean(), all.WorstShift(),
              100. * all.Within(1.) / n, in2, all.WorstRatio(), all.Weak(), all.fits);
  const bool coverage = in2 >= 90. && in2 <= 98.;
  const bool within4 = all.WorstRatio() <= 4.;
  std::printf(
      "\nbars: %d of %zu rigs meet MAE <= 0.10, max <= 0.40, shift <= 0.15 mm; pooled 2-sigma "
      "coverage %.1f %% (90-98) %s; worst |error| / sigma %.1f (<= 4) %s\n",
      met, rigs.size(), in2, coverage ? "met" : "NOT MET", all.WorstRatio(),
      within4 ? "met" : "NOT MET");
  return met == static_cast<int>(rigs.size()) && coverage && within4;
}

void WriteCsv(const std::string& path, const std::vector<RigResult>& rigs) {
  std::ofstream out(path);
  out << "seed,frame,height_mm,error_mm,sigma_mm,weak,fit\n";
  for (const RigResult& r : rigs) {
    for (const Diameter& d : r.diameters) {
      out << fmt::format("{},{},{:g},{:.5f},{:.5f},{:d},{:d}\n", r.seed, d.frame, d.height,
                         d.error, d.sigma, d.weak, d.fit);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"Accuracy and uncertainty of `tubescope process` on rigs of the validation family"};
  std::string seeds = "2000:2020", dir = "/tmp/tubescope-family", csv, section_axis = "rest";
  std::string calibration = "calibrated";
  int frames = 6, jobs = 2, samples = UncertaintyOptions{}.samples;
  bool check = false, list = false;
  ProcessOptions po;
  cli.add_option("--seeds", seeds, "Rig seeds A:B (B excluded)")->capture_default_str();
  cli.add_option("--frames", frames, "Frames per record")->capture_default_str();
  cli.add_option("--jobs", jobs, "Frames at once")->capture_default_str();
  cli.add_option("--samples", samples, "Calibration draws per frame")->capture_default_str();
  cli.add_option("--dir", dir, "Where the records are kept between runs")->capture_default_str();
  cli.add_option("--csv", csv, "Write every diameter's error and sigma here");
  cli.add_option("--section-axis", section_axis, "rest or frame (process --section-axis)")
      ->capture_default_str();
  cli.add_option("--calibration", calibration, "calibrated (from the record's views) or true")
      ->check(CLI::IsMember({"calibrated", "true"}))
      ->capture_default_str();
  cli.add_flag("--list", list, "Print each seed's rig without rendering");
  HeightFieldOptions& hf = po.pipeline.height_field;
  cli.add_option("--cell-mm", hf.cell_mm, "The height field's cell (mm)")->capture_default_str();
  cli.add_option("--smooth-cells", hf.smooth_cells, "The height field's smoothing half-width")
      ->capture_default_str();
  StaggerOptions& so = po.pipeline.stagger;
  cli.add_option("--stagger-arc", so.max_arc_angle_deg, "The stagger's arc half-angle (deg)")
      ->capture_default_str();
  cli.add_option("--stagger-oval", so.ovalization, "The stagger's ovalization term")
      ->capture_default_str();
  cli.add_option("--cylinder-iterations", po.pipeline.cylinder.max_iterations,
                 "The cylinder fit's iteration limit")
      ->capture_default_str();
  cli.add_flag("--check", check, "Exit 1 when a bar is not met");
  CLI11_PARSE(cli, argc, argv);
  KeepFreedMemoryForReuse();
  const auto colon = seeds.find(':');
  if (colon == std::string::npos) {
    std::fprintf(stderr, "--seeds: expected A:B, got '%s'\n", seeds.c_str());
    return 2;
  }
  const std::uint64_t first = std::stoull(seeds.substr(0, colon));
  const std::uint64_t last = std::stoull(seeds.substr(colon + 1));
  po.jobs = jobs;
  po.pipeline.uncertainty.samples = samples;
  po.pipeline.section_axis = options::Parse<SectionAxis>(section_axis, "--section-axis");
  if (list) {
    for (std::uint64_t seed = first; seed < last; ++seed) {
      std::printf("%-6llu %s\n", static_cast<unsigned long long>(seed),
                  sim::DrawnRigSummary(sim::DrawnRig(seed, frames)).c_str());
    }
    return 0;
  }
  std::vector<RigResult> rigs;
  for (std::uint64_t seed = first; seed < last; ++seed) {
    std::printf("rig %llu (%llu of %llu) ...\n", static_cast<unsigned long long>(seed),
                static_cast<unsigned long long>(seed - first + 1),
                static_cast<unsigned long long>(last - first));
    std::fflush(stdout);
    rigs.push_back(RunRig(seed, frames, po, fs::path(dir) / fmt::format("rig-{}-{}", seed, frames),
                          calibration));
  }
  std::printf("\n%-6s %4s %8s %8s %8s %9s %7s %7s %8s %5s %4s\n", "seed", "n", "MAE mm",
              "max mm", "mean mm", "shift mm", "<=1s %", "<=2s %", "max e/s", "weak", "fit");
  for (const RigResult& r : rigs) PrintRow(r);
  const bool ok = PrintPooled(rigs);
  if (!csv.empty()) WriteCsv(csv, rigs);
  return check && !ok ? 1 : 0;
}
