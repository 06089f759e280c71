// `tubescope process` and `export` end to end on a short simulated record (pair B knocked by
// 4 mm from frame 1 on) with the simulator's exact calibration: accuracy against the truth,
// resuming, --force, failing frames, untouched inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "acquisition/sim/simulate_record.h"
#include "analysis/record_processing.h"
#include "analysis/surface_mesh.h"
#include "core/store.h"
#include "core/test_record.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

class ProcessCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    sim::SimConfig c = sim::Preset("default");
    c.frames = 3;
    c.shift_from_frame = 1;
    c.calibration_images = false;
    source_ = testing::CachedSimRecord("process-cli-3", c);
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
  static testing::TempDir* dir_;
  static fs::path source_;
};
testing::TempDir* ProcessCli::dir_ = nullptr;
fs::path ProcessCli::source_;

TEST_F(ProcessCli, MeasuresEveryFrameWithinTheBars) {
  const fs::path rec = Copy("full");
  const auto before = testing::ChecksumTree(rec, "results");
  const auto r = testing::RunTubescope({"process", rec.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("3 processed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("RMSE"), std::string::npos) << r.out;  // metrics table vs the laser
  EXPECT_EQ(testing::ChecksumTree(rec, "results"), before) << "inputs were modified";

  auto store = Store::Open(rec / "results" / "tubescope.db");
  EXPECT_EQ(store->CountFrames().done, 3);
  std::map<std::pair<int, double>, double> truth;
  for (const LaserReading& t : ReadDiameterCsv(Truth() / "diameters.csv")) {
    truth[{static_cast<int>(std::lround(t.timestamp_s / 60.)), t.height_mm}] = t.diameter_mm;
  }
  double sum_corr = 0., max_corr = 0., sum_unc = 0.;
  int n = 0, n_unc = 0;
  for (const Measurement& m : store->Measurements()) {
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
  // Issue 5's bars.
  EXPECT_LE(max_corr, 1.0);
  EXPECT_LE(sum_corr / n, 0.3);
  EXPECT_GT(sum_unc / n_unc, 5. * sum_corr / n);

  const auto stagger = store->FrameStagger(2);
  ASSERT_TRUE(stagger);
  // Issue 5's bar: the estimated shift within 0.3 mm of the true one.
  const double shift_error = std::hypot(stagger->px_mm - 3.2, stagger->pz_mm + 2.4);
  std::printf("frame 2 stagger (%.3f, %.3f), error %.3f mm\n", stagger->px_mm, stagger->pz_mm,
              shift_error);
  EXPECT_LE(shift_error, 0.3);

  const auto cylinders = store->Cylinders(2);
  ASSERT_EQ(cylinders.size(), 2u);  // corrected and uncorrected
  for (const CylinderRow& c : cylinders) {
    EXPECT_NEAR(c.axis[1], -1., 1e-3);  // world up is -y
    EXPECT_NEAR(c.radius_mm, 101.65, c.method == Method::kCorrected ? 0.6 : 2.5);
  }
  const auto artifacts = store->Artifacts(1);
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

  const fs::path csv = rec / "out.csv";
  const auto e = testing::RunTubescope({"export", rec.string(), "--csv", csv.string()});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const std::string text = testing::ReadFile(csv);
  EXPECT_EQ(text.rfind("frame,timestamp_s,height_mm,diameter_mm,", 0), 0u) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 7) << text;  // header + 3 x 2
}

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
    auto store = Store::Open(rec / "results" / "tubescope.db");
    EXPECT_EQ(store->CountFrames().done, 2);
    EXPECT_EQ(store->CountFrames().pending, 1);
  }
  r = testing::RunTubescope({"process", rec.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 processed, 2 already done (skipped)"), std::string::npos) << r.out;
  r = testing::RunTubescope({"process", rec.string(), "--frames", "2", "--force"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("frames in range 1: 1 processed, 0 already done"), std::string::npos)
      << r.out;
  auto store = Store::Open(rec / "results" / "tubescope.db");
  EXPECT_EQ(store->CountFrames().done, 3);
  EXPECT_EQ(store->Runs().size(), 3u);
  EXPECT_EQ(store->IntegrityCheck(), "ok");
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
    auto store = Store::Open(rec / "results" / "tubescope.db");
    EXPECT_EQ(store->Frame(0)->status, FrameStatus::kDone);
    EXPECT_EQ(store->Frame(1)->status, FrameStatus::kFailed);
    EXPECT_NE(store->Frame(2)->reason.find("cam0.png"), std::string::npos);
    EXPECT_TRUE(store->Measurements(1).empty());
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

}  // namespace
}  // namespace tubescope
