// `tubescope process` and `export` end to end on a short simulated record (pair B knocked by
// 4 mm from frame 1 on) with the simulator's exact calibration: accuracy against the truth,
// resuming, --force, failing frames, untouched inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <opencv2/imgcodecs.hpp>
#include "acquisition/sim/simulate_record.h"

#include "analysis/pipeline/frame_pipeline.h"
#include "analysis/processing/record_processing.h"
#include "analysis/results/result_store.h"
#include "analysis/surface/surface_mesh.h"
#include "calibration/calibration.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

// A record's database with its run and result stores.
struct Db {
  explicit Db(const fs::path& file) : db(Database::Open(file)), runs(*db), results(*db) {}
  std::unique_ptr<Database> db;
  RunStore runs;
  ResultStore results;
};

class ProcessCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    source_ = testing::ThreeFrameRecord();
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  // A fresh copy of the record with the true calibration in results/.
  static fs::path Copy(const std::string& name) {
    const fs::path rec = *dir_ / name;
    testing::CopyTree(source_, rec);
    fs::create_directories(rec / "results");
    fs::copy_file(Truth() / "calibration.yaml", rec / "results" / "calibration.yaml");
    return rec;
  }
  static fs::path Truth() { return source_.parent_path() / "rec.truth"; }
  static void CheckDicBars(const std::string& images);
  static testing::TempDir* dir_;
  static fs::path source_;
};
testing::TempDir* ProcessCli::dir_ = nullptr;
fs::path ProcessCli::source_;

// Frame 2's cylinders (both methods, the axis along world up, the radius near the truth) and
// frame 1's mesh (its file, faces and radial deviation).
void CheckCylindersAndMesh(const fs::path& rec, Db& store) {
  const auto cylinders = store.results.Cylinders(2);
  ASSERT_EQ(cylinders.size(), 2u);  // corrected and uncorrected
  for (const CylinderRow& c : cylinders) {
    EXPECT_NEAR(c.axis[1], -1., 1e-3);  // world up is -y
    EXPECT_NEAR(c.radius_mm, 101.65, c.method == Method::kCorrected ? 0.6 : 2.5);
  }
  const auto artifacts = store.results.Artifacts(1);
  ASSERT_EQ(artifacts.size(), 1u);
  const TriangleMesh mesh = LoadPly(rec / "results" / artifacts[0].path);
  EXPECT_EQ(static_cast<std::int64_t>(mesh.faces.size()), artifacts[0].face_count);
  EXPECT_GT(mesh.faces.size(), 5000u);
  // Radial deviation of an almost undeformed frame: small everywhere except at the trimmed
  // border.
  std::vector<float> dev = mesh.deviation_mm;
  std::nth_element(dev.begin(), dev.begin() + dev.size() / 2, dev.end(),
                   [](float a, float b) { return std::abs(a) < std::abs(b); });
  EXPECT_LT(std::abs(dev[dev.size() / 2]), 1.0);
}

// The CSV export: its header and a row per frame and section.
void CheckExport(const fs::path& rec) {
  const fs::path csv = rec / "out.csv";
  const auto e = testing::RunTubescope({"export", rec.string(), "--csv", csv.string()});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const std::string text = testing::ReadFile(csv);
  EXPECT_EQ(text.rfind("frame,timestamp_s,height_mm,diameter_mm,", 0), 0u) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 7) << text;  // header + 3 x 2
}

TEST_F(ProcessCli, MeasuresEveryFrameWithinTheBars) {
  const fs::path rec = Copy("full");
  const auto before = testing::ChecksumTree(rec, "results");
  const auto r = testing::RunTubescope({"process", rec.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("3 processed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("RMSE"), std::string::npos) << r.out;  // metrics table vs the laser
  EXPECT_EQ(testing::ChecksumTree(rec, "results"), before) << "inputs were modified";

  Db store(rec / "results" / "tubescope.db");
  EXPECT_EQ(store.runs.CountFrames().done, 3);
  std::map<std::pair<int, double>, double> truth;
  for (const LaserReading& t : ReadDiameterCsv(Truth() / "diameters.csv")) {
    truth[{static_cast<int>(std::lround(t.timestamp_s / 60.)), t.height_mm}] = t.diameter_mm;
  }
  double sum_corr = 0., max_corr = 0., sum_unc = 0.;
  int n = 0, n_unc = 0;
  for (const Measurement& m : store.results.Measurements()) {
    const double err = m.diameter_mm - truth.at({m.frame, m.height_mm});
    std::printf("frame %d h %g %s %s: %.3f (error %+.3f)\n", m.frame, m.height_mm,
                ToString(m.method).c_str(), ToString(m.estimator).c_str(), m.diameter_mm, err);
    if (m.method == Method::kCorrected && m.estimator == Estimator::kMesh) {
      sum_corr += std::abs(err);
      max_corr = std::max(max_corr, std::abs(err));
      ++n;
    }
    if (m.method == Method::kUncorrected && m.frame >= 1) {
      sum_unc += std::abs(err);
      ++n_unc;
    }
  }
  ASSERT_EQ(n, 6);  // 3 frames x 2 sections
  std::printf("corrected mesh MAE %.3f mm, max %.3f mm; uncorrected (shifted frames) MAE %.3f\n",
              sum_corr / n, max_corr, sum_unc / n_unc);
  // The accuracy bars: max <= 1 mm, MAE <= 0.3 mm, uncorrected >= 5x corrected.
  EXPECT_LE(max_corr, 1.0);
  EXPECT_LE(sum_corr / n, 0.3);
  EXPECT_GT(sum_unc / n_unc, 5. * sum_corr / n);

  const auto staggers = store.results.FrameStagger(2);
  ASSERT_EQ(staggers.size(), 1u);
  const Stagger& stagger = staggers[0];
  EXPECT_EQ(stagger.pair, "B");
  EXPECT_EQ(stagger.reference_pair, "A");
  // The shift bar: the estimated shift within 0.3 mm of the true one.
  const double shift_error = std::hypot(stagger.px_mm - 3.2, stagger.pz_mm + 2.4);
  std::printf("frame 2 stagger (%.3f, %.3f), error %.3f mm, RMS %.3f mm\n", stagger.px_mm,
              stagger.pz_mm, shift_error, stagger.rms_mm.value_or(-1.));
  EXPECT_LE(shift_error, 0.3);
  // A true RMS of the slice residuals: stereo noise is a few tenths of a millimetre.
  ASSERT_TRUE(stagger.rms_mm.has_value());
  EXPECT_GT(*stagger.rms_mm, 0.02);
  EXPECT_LT(*stagger.rms_mm, 1.0);
  // The truth calibration was put there by hand: no calibrations row to point to.
  EXPECT_FALSE(store.runs.Frame(2)->calibration_id.has_value());

  ASSERT_NO_FATAL_FAILURE(CheckCylindersAndMesh(rec, store));
  CheckExport(rec);
}

// `--matcher dic` end to end (the true calibration), in the rectified images (the
// default) and in the raw ones (`--dic-images raw`): the options reach the pipeline and the
// stored run, and the DIC matcher's bars hold on this record: corrected mesh diameters MAE <= 0.10
// mm, max <= 0.40 mm, the stagger within 0.15 mm (the fit estimator is printed).
void ProcessCli::CheckDicBars(const std::string& images) {
  const fs::path rec = Copy("dic-" + images);
  const auto r =
      testing::RunTubescope({"process", rec.string(), "--matcher", "dic", "--dic-images", images});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  Db store(rec / "results" / "tubescope.db");
  const std::string options = store.runs.Runs().back().info.options_json;
  EXPECT_NE(options.find("\"matcher\":\"dic\""), std::string::npos) << options;
  EXPECT_NE(options.find("\"dic_images\":\"" + images + "\""), std::string::npos) << options;
  std::map<std::pair<int, double>, double> truth;
  for (const LaserReading& t : ReadDiameterCsv(Truth() / "diameters.csv")) {
    truth[{static_cast<int>(std::lround(t.timestamp_s / 60.)), t.height_mm}] = t.diameter_mm;
  }
  std::map<Estimator, std::vector<double>> errors;
  for (const Measurement& m : store.results.Measurements()) {
    if (m.method != Method::kCorrected) continue;
    errors[m.estimator].push_back(std::abs(m.diameter_mm - truth.at({m.frame, m.height_mm})));
  }
  auto mae = [](const std::vector<double>& e) {
    double sum = 0.;
    for (double v : e) sum += v;
    return e.empty() ? -1. : sum / e.size();
  };
  auto worst = [](const std::vector<double>& e) {
    return e.empty() ? -1. : *std::max_element(e.begin(), e.end());
  };
  const auto& mesh = errors[Estimator::kMesh];
  const auto& fit = errors[Estimator::kFit];
  const auto staggers = store.results.FrameStagger(2);
  ASSERT_EQ(staggers.size(), 1u);
  const double shift_error = std::hypot(staggers[0].px_mm - 3.2, staggers[0].pz_mm + 2.4);
  std::printf(
      "dic (%s images): corrected mesh MAE %.3f / max %.3f mm (%zu), fit MAE %.3f / max %.3f mm "
      "(%zu); frame 2 shift error %.3f mm\n",
      images.c_str(), mae(mesh), worst(mesh), mesh.size(), mae(fit), worst(fit), fit.size(),
      shift_error);
  ASSERT_EQ(mesh.size(), 6u);  // 3 frames x 2 sections
  ASSERT_EQ(fit.size(), 6u);
  EXPECT_LE(mae(mesh), 0.10);
  EXPECT_LE(worst(mesh), 0.40);
  EXPECT_LE(worst(fit), 0.40);
  EXPECT_LE(shift_error, 0.15);
}

TEST_F(ProcessCli, DicMatcherMeetsItsBars) { CheckDicBars("rectified"); }
TEST_F(ProcessCli, DicMatcherInTheRawImagesMeetsItsBars) { CheckDicBars("raw"); }

TEST_F(ProcessCli, ReportHasTheCurvesAndRenderings) {
  const fs::path rec = Copy("report");
  ASSERT_EQ(testing::RunTubescope({"process", rec.string()}).exit_code, 0);
  const auto r = testing::RunTubescope({"report", rec.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const fs::path dir = rec / "results" / "report";
  const std::string html = testing::ReadFile(dir / "report.html");
  for (const char* s :
       {"Diameters against the laser", "diameter_150.png", "stagger.png", "bulge.png",
        "deformation_000000.png", "radial_map_000002.png", "<td class=l>process</td>"}) {
    EXPECT_NE(html.find(s), std::string::npos) << s;
  }
  for (const char* f : {"diameter_150.png", "diameter_450.png", "stagger.png", "bulge.png",
                        "deformation_000002.png", "radial_map_000000.png"}) {
    EXPECT_GT(fs::file_size(dir / f), 5000u) << f;
  }
}

TEST_F(ProcessCli, ResumesSkipsDoneFramesAndRedoesThemWithForce) {
  const fs::path rec = Copy("resume");
  auto r = testing::RunTubescope({"process", rec.string(), "--frames", "0:1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    Db store(rec / "results" / "tubescope.db");
    EXPECT_EQ(store.runs.CountFrames().done, 2);
    EXPECT_EQ(store.runs.CountFrames().pending, 1);
  }
  r = testing::RunTubescope({"process", rec.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 processed, 2 already done (skipped)"), std::string::npos) << r.out;
  r = testing::RunTubescope({"process", rec.string(), "--frames", "2", "--force"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("frames in range 1: 1 processed, 0 already done"), std::string::npos)
      << r.out;
  Db store(rec / "results" / "tubescope.db");
  EXPECT_EQ(store.runs.CountFrames().done, 3);
  EXPECT_EQ(store.runs.Runs().size(), 3u);
  EXPECT_EQ(store.db->IntegrityCheck(), "ok");
}

TEST_F(ProcessCli, FailingFramesAreMarkedAndTheOthersGoOn) {
  const fs::path rec = Copy("broken");
  const fs::path saved = *dir_ / "saved";
  fs::create_directories(saved);
  fs::rename(rec / "frames" / "000001" / "cam2.png", saved / "cam2.png");
  fs::copy_file(rec / "frames" / "000002" / "cam0.png", saved / "cam0.png");
  testing::WriteFile(rec / "frames" / "000002" / "cam0.png", "not a png");
  auto r = testing::RunTubescope({"process", rec.string(), "--jobs", "2"});
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("FAILED frame 1: missing image(s): frames/000001/cam2.png"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("FAILED frame 2: camera cam0: cannot read frames/000002/cam0.png"),
            std::string::npos)
      << r.out;
  {
    Db store(rec / "results" / "tubescope.db");
    EXPECT_EQ(store.runs.Frame(0)->status, FrameStatus::kDone);
    EXPECT_EQ(store.runs.Frame(1)->status, FrameStatus::kFailed);
    EXPECT_NE(store.runs.Frame(2)->reason.find("cam0.png"), std::string::npos);
    EXPECT_TRUE(store.results.Measurements(1).empty());
  }
  // The images come back: the failed frames are retried, the done one is left alone.
  fs::rename(saved / "cam2.png", rec / "frames" / "000001" / "cam2.png");
  fs::remove(rec / "frames" / "000002" / "cam0.png");
  fs::rename(saved / "cam0.png", rec / "frames" / "000002" / "cam0.png");
  r = testing::RunTubescope({"process", rec.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("2 processed, 1 already done"), std::string::npos) << r.out;
}

TEST_F(ProcessCli, NeedsACalibration) {
  const fs::path rec = *dir_ / "uncalibrated";
  testing::CopyTree(source_, rec);
  const auto r = testing::RunTubescope({"process", rec.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("calibration.yaml: no calibration; run `tubescope calibrate"),
            std::string::npos)
      << r.err;
  const auto bad = testing::RunTubescope({"process", rec.string(), "--frames", "5:x"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--frames '5:x'"), std::string::npos) << bad.err;
}

// Provenance: the options stored with a run are complete, so a frame re-run from the run row
// alone (nothing else known about how it was made) gives the stored numbers exactly.
// The sigmas end to end: a calibration with covariances gives every corrected diameter, shift
// and cylinder its sigma, stored and exported; the same frame processed again draws the same
// calibrations (the same digits); --uncertainty-samples 0 stores none. The covariance here is
// set by hand (the true calibration has none): sigmas of 0.1 px on the principal points and
// 1e-4 rad on the pair's rotation, a corner noise of 0.05 px.
// Every corrected diameter, shift and cylinder has its sigma (the uncorrected ones none).
void CheckSigmasStored(const fs::path& rec, std::vector<Measurement>* first) {
  Db store(rec / "results" / "tubescope.db");
  *first = store.results.Measurements();
  int with_sigma = 0;
  for (const Measurement& m : *first) {
    if (m.method == Method::kUncorrected) {
      EXPECT_FALSE(m.sigma.has_value());  // biased by the stagger by design: no sigma
      continue;
    }
    ASSERT_TRUE(m.sigma.has_value()) << m.frame << " " << m.height_mm;
    const SigmaBudget& b = *m.sigma;
    std::printf(
        "frame %d h %g %s: sigma %.4f (calibration %.4f matching %.4f stagger %.4f "
        "fit %.4f) mm\n",
        m.frame, m.height_mm, ToString(m.estimator).c_str(), b.Total(), b.calibration_mm,
        b.matching_mm, b.stagger_mm, b.fit_mm);
    EXPECT_GT(b.calibration_mm, 0.);
    EXPECT_GT(b.stagger_mm, 0.);
    EXPECT_GT(b.Total(), 0.005);
    EXPECT_LT(b.Total(), 1.0);
    ++with_sigma;
  }
  EXPECT_EQ(with_sigma, 12);  // 3 frames x 2 sections x mesh and fit
  const Stagger st = store.results.FrameStagger(2).at(0);
  ASSERT_TRUE(st.sigma_px_mm && st.sigma_pz_mm);
  EXPECT_GT(*st.sigma_px_mm, 0.);
  EXPECT_LT(*st.sigma_px_mm, 1.);
  for (const CylinderRow& c : store.results.Cylinders(2)) {
    EXPECT_EQ(c.radius_sigma_mm.has_value(), c.method == Method::kCorrected);
  }
}

// The report's budget table: a row per section and estimator, each naming its dominant part.
void CheckBudgetTable(const fs::path& rec) {
  const auto rep = testing::RunTubescope({"report", rec.string()});
  ASSERT_EQ(rep.exit_code, 0) << rep.out << rep.err;
  const std::string html = testing::ReadFile(rec / "results" / "report" / "report.html");
  const std::size_t at = html.find("<h2 id=uncertainty-budget>Uncertainty budget</h2>");
  ASSERT_NE(at, std::string::npos);
  const std::string table = html.substr(at, html.find("</table>", at) - at);
  int rows = 0;
  for (std::size_t k = table.find("<tr><td>"); k != std::string::npos;
       k = table.find("<tr><td>", k + 1)) {
    ++rows;
  }
  EXPECT_EQ(rows, 4) << table;  // 150 and 450 mm, mesh and fit
  int named = 0;  // "stagger (2), fit (1)": the parts that dominate, with their frames
  for (const char* part : {"calibration (", "matching (", "stagger (", "fit ("}) {
    for (std::size_t k = table.find(part); k != std::string::npos; k = table.find(part, k + 1))
      ++named;
  }
  EXPECT_GE(named, 4) << table;
}

// The export's sigma columns, filled.
void CheckSigmaColumns(const fs::path& rec) {
  const fs::path csv = rec / "out.csv";
  ASSERT_EQ(testing::RunTubescope({"export", rec.string(), "--csv", csv.string()}).exit_code, 0);
  const std::string text = testing::ReadFile(csv);
  const std::string header = text.substr(0, text.find('\n'));
  EXPECT_NE(header.find(",diameter_sigma_mm,diameter_fit_sigma_mm,stagger_sigma_px_mm,"
                        "stagger_sigma_pz_mm,sigma_dominant"),
            std::string::npos)
      << header;
  const std::string row =
      text.substr(header.size() + 1, text.find('\n', header.size() + 1) - header.size() - 1);
  std::vector<std::string> fields;
  for (std::size_t a = 0, b; a <= row.size(); a = b + 1) {
    b = std::min(row.find(',', a), row.size());
    fields.push_back(row.substr(a, b - a));
  }
  // The five sigma columns, then the flag (empty: this rig's crossings are all well seen).
  ASSERT_GE(fields.size(), 6u);
  EXPECT_EQ(header.substr(header.rfind(',') + 1), "diameter_flag");
  for (std::size_t k = fields.size() - 6; k + 1 < fields.size(); ++k)
    EXPECT_FALSE(fields[k].empty()) << "column " << k << " of " << row;  // the sigma columns
  EXPECT_TRUE(fields.back().empty()) << row;
}

// Frame 1 processed again draws the same calibrations: the same calibration parts.
void CheckSameDraws(const fs::path& rec, const std::vector<Measurement>& first) {
  const auto r = testing::RunTubescope(
      {"process", rec.string(), "--uncertainty-samples", "6", "--force", "--frames", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  Db store(rec / "results" / "tubescope.db");
  const std::vector<Measurement> again = store.results.Measurements(1);
  int compared = 0;
  for (const Measurement& a : again) {
    for (const Measurement& f : first) {
      if (f.frame != 1 || f.height_mm != a.height_mm || f.method != a.method ||
          f.estimator != a.estimator || !f.sigma) {
        continue;
      }
      ASSERT_TRUE(a.sigma.has_value());
      EXPECT_EQ(a.sigma->calibration_mm, f.sigma->calibration_mm);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 4);
}

// Frame 1 with the draws moving every point instead of a third (the default): the same draws
// measure the same calibration parts to within a quarter (a third's changes taken from those
// points' own nominal measurement).
void CheckStridedDraws(const fs::path& rec, const std::vector<Measurement>& first) {
  const auto r =
      testing::RunTubescope({"process", rec.string(), "--uncertainty-samples", "6",
                             "--uncertainty-draw-stride", "1", "--force", "--frames", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  Db store(rec / "results" / "tubescope.db");
  int compared = 0;
  for (const Measurement& a : store.results.Measurements(1)) {
    for (const Measurement& f : first) {
      if (f.frame != 1 || f.height_mm != a.height_mm || f.method != a.method ||
          f.estimator != a.estimator || !f.sigma) {
        continue;
      }
      ASSERT_TRUE(a.sigma.has_value());
      std::printf("frame 1 h %g %s: calibration part %.4f mm (a third of the points %.4f)\n",
                  a.height_mm, ToString(a.estimator).c_str(), a.sigma->calibration_mm,
                  f.sigma->calibration_mm);
      EXPECT_NEAR(a.sigma->calibration_mm, f.sigma->calibration_mm, 0.25 * a.sigma->calibration_mm);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 4);
}

TEST_F(ProcessCli, StoresAndExportsEachDiametersSigma) {
  const fs::path rec = Copy("sigma");
  const fs::path yaml = rec / "results" / "calibration.yaml";
  Calibration cal = Calibration::Load(yaml);
  for (PairCalibration& p : cal.pairs) {
    p.covariance = cv::Mat::zeros(24, 24, CV_64F);
    for (int k : {2, 3, 11, 12}) p.covariance.at<double>(k, k) = 0.01;  // cx, cy (px^2)
    for (int k : {18, 19, 20}) p.covariance.at<double>(k, k) = 1e-8;    // R (rad^2)
    p.corner_sigma_px = 0.05;
  }
  cal.Save(yaml);
  auto r = testing::RunTubescope({"process", rec.string(), "--uncertainty-samples", "6"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::vector<Measurement> first;
  ASSERT_NO_FATAL_FAILURE(CheckSigmasStored(rec, &first));
  ASSERT_NO_FATAL_FAILURE(CheckBudgetTable(rec));
  ASSERT_NO_FATAL_FAILURE(CheckSigmaColumns(rec));
  ASSERT_NO_FATAL_FAILURE(CheckSameDraws(rec, first));
  ASSERT_NO_FATAL_FAILURE(CheckStridedDraws(rec, first));
  r = testing::RunTubescope(
      {"process", rec.string(), "--uncertainty-samples", "0", "--force", "--frames", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  Db store(rec / "results" / "tubescope.db");
  for (const Measurement& m : store.results.Measurements(1)) EXPECT_FALSE(m.sigma.has_value());
}

TEST_F(ProcessCli, StoredOptionsAloneReproduceAFrame) {
  const fs::path rec = Copy("provenance");
  const TestRecord record = TestRecord::Open(rec);
  ProcessOptions o;  // not the defaults, so that defaults could not reproduce it
  o.pipeline.stereo.block_size = 5;
  o.pipeline.stereo.uniqueness_ratio = 12;
  o.pipeline.filter.sor_stddev = 1.5;
  o.pipeline.stagger.slices = 10;
  o.pipeline.cylinder.trim_sigma = 2.5;
  o.pipeline.mesh.poisson_depth = 7;
  o.pipeline.section.slab_mm = 6.;
  o.pipeline.section.circle.huber_mm = 0.4;
  o.first_frame = o.last_frame = 1;
  o.jobs = 1;
  o.save_mesh = false;
  std::int64_t run = 0;
  {
    Db store(record.database_path());
    run = store.runs.BeginRun({"process", "test", OptionsJson(o)});
    const ProcessSummary summary = ProcessRecord(record, *store.db, run, o);
    ASSERT_EQ(summary.processed, 1);
    store.runs.FinishRun(run, RunStatus::kFinished);
  }
  Db store(record.database_path());
  const ProcessOptions stored = ProcessOptionsFromJson(store.runs.Run(run)->info.options_json);
  ASSERT_EQ(stored.pipeline.mesh.poisson_depth, 7);
  const PreparedCalibration calibration(Calibration::Load(record.calibration_yaml_path()),
                                        record.rig());
  std::map<std::string, cv::Mat> images;
  for (const Camera& c : record.rig().cameras) {
    images[c.id] = cv::imread(record.frame_image(1, c.id).string(), cv::IMREAD_UNCHANGED);
  }
  // Frame 1's sections are perpendicular to the axis at rest, frame 0's.
  const RestAxisResult rest = MeasureRestAxis(record, calibration, stored.pipeline);
  ASSERT_TRUE(rest.ok) << rest.message;
  ASSERT_EQ(rest.frame, 0);
  const FrameResult again =
      ProcessFrame(images, calibration, record.rig(), stored.pipeline, rest.axis_world);
  std::vector<Measurement> expected = store.results.Measurements(1);
  std::vector<Measurement> got = FrameMeasurements(1, again);
  for (auto* v : {&expected, &got}) {
    std::sort(v->begin(), v->end(), [](const Measurement& a, const Measurement& b) {
      return std::tie(a.height_mm, a.method, a.estimator) <
             std::tie(b.height_mm, b.method, b.estimator);
    });
  }
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].height_mm, expected[i].height_mm);
    EXPECT_EQ(got[i].method, expected[i].method);
    EXPECT_EQ(got[i].estimator, expected[i].estimator);
    EXPECT_EQ(got[i].diameter_mm, expected[i].diameter_mm) << i;
  }
  // The shift agrees to rounding only: Ceres sums the stagger fit's two threads' parts in
  // whichever order they finish (~1e-15 mm); the clouds are float, so the diameters above
  // are bit-identical all the same.
  const Stagger stagger = store.results.FrameStagger(1).at(0);
  EXPECT_NEAR(again.stagger.at("B").shift.x(), stagger.px_mm, 1e-9);
  EXPECT_NEAR(again.stagger.at("B").shift.z(), stagger.pz_mm, 1e-9);
}

// Options are checked at the command boundary: a bad value is a usage error on one line and
// the record's database is not even created.
TEST_F(ProcessCli, BadOptionIsRefusedBeforeAnythingIsWritten) {
  const fs::path rec = Copy("bad-option");
  const auto r = testing::RunTubescope({"process", rec.string(), "--reference-pair", "C"});
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("option pipeline.reference_pair = 'C': expected a pair of the rig (A, B)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(rec / "results" / "tubescope.db"));
}

}  // namespace
}  // namespace tubescope
