// The bulge and its onset, end to end on simulated records: a column that starts to buckle in its
// 4th cycle (the simulator's onset parameter; sway, tilt, ovalization and pair B's shift as in the
// default test), processed, its controller log imported with the known offset, exported:
// the bulge amplitude about the local axis within 0.3 mm of the truth (the largest r - R of
// the simulated surface) on every frame, the onset within one cycle of the truth, the cycles
// table and the report's Cycles section with its hysteresis plots; and on the undeformed
// preset no onset.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>

#include "acquisition/sim/sim_rig.h"
#include "core/util/csv.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

void Process(const fs::path& rec) {
  const auto r = testing::RunTubescope(
      {"process", rec.string(), "--jobs", "2", "--uncertainty-samples", "0"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

TEST(CyclesCli, BulgeAmplitudeAndOnsetOfABucklingColumnMatchTheTruth) {
  const sim::SimConfig config = testing::BucklingConfig();
  const sim::SimRig truth(config);
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  testing::CopyBucklingRecordCalibrated(rec);
  Process(rec);
  const fs::path log = testing::BucklingRecord().string() + ".truth/controller_log.csv";
  auto r = testing::RunTubescope({"load-history", "import", rec.string(), "--csv", log.string(),
                                  "--offset", std::to_string(config.controller_offset_s)});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  r = testing::RunTubescope({"export", rec.string(), "--frames-csv", (tmp / "f.csv").string(),
                             "--cycles-csv", (tmp / "c.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::printf("%s", r.out.c_str());

  const CsvTable f = CsvTable::Read(tmp / "f.csv");
  ASSERT_EQ(f.rows().size(), static_cast<std::size_t>(config.frames));
  int onset_cycle = -1, onset_rows = 0;
  double worst = 0.;
  for (const CsvTable::Row& row : f.rows()) {
    const int frame = static_cast<int>(f.Integer(row, f.Column("frame")));
    const double want = truth.SpecimenAt(frame).PeakRadialDeviation().deviation_mm;
    const double got = f.Number(row, f.Column("bulge_amplitude_mm"));
    std::printf("frame %2d cycle %lld: bulge %.3f mm, truth %.3f mm, band %s\n", frame,
                f.Integer(row, f.Column("cycle")), got, want,
                row.cells.at(f.Column("bulge_band_mm")).c_str());
    EXPECT_NEAR(got, want, 0.3) << "frame " << frame;  // the bar
    worst = std::max(worst, std::abs(got - want));
    if (f.Integer(row, f.Column("bulge_onset")) == 1) {
      ++onset_rows;
      onset_cycle = static_cast<int>(f.Integer(row, f.Column("cycle")));
      EXPECT_NEAR(f.Number(row, f.Column("bulge_height_mm")), config.final_deformation.bulge_height_mm, 15.);
    }
  }
  std::printf("worst bulge error %.3f mm; onset cycle %d (truth %d)\n", worst, onset_cycle,
              config.bulge_onset_cycle);
  EXPECT_EQ(onset_rows, 1);
  EXPECT_NEAR(onset_cycle, config.bulge_onset_cycle, 1);  // the bar

  const CsvTable c = CsvTable::Read(tmp / "c.csv");
  ASSERT_EQ(c.rows().size(), 6u);  // 12 peaks: cycles 1-6
  for (const CsvTable::Row& row : c.rows()) {
    const int cycle = static_cast<int>(c.Integer(row, c.Column("cycle")));
    EXPECT_EQ(c.Integer(row, c.Column("onset")), cycle == onset_cycle ? 1 : 0);
    // The 150 mm section grows with the buckle; before it only ovalization (< 0.5 mm).
    const double change = c.Number(row, c.Column("peak_change_150_mm"));
    if (cycle < config.bulge_onset_cycle) {
      EXPECT_LT(std::abs(change), 0.5) << "cycle " << cycle;
    } else if (cycle > config.bulge_onset_cycle) {
      EXPECT_GT(change, 2.) << "cycle " << cycle;
    }
  }

  // The report's Cycles section: the onset stated, the loops drawn (the 150 mm curve's blue).
  r = testing::RunTubescope({"report", rec.string(), "--out", (tmp / "report").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string html = testing::ReadFile(tmp / "report" / "report.html");
  EXPECT_NE(html.find("Cycles and local buckling"), std::string::npos);
  EXPECT_NE(html.find("Bulge onset</b> at frame"), std::string::npos);
  const cv::Mat loop = cv::imread((tmp / "report" / "hysteresis_diameter_displacement.png").string());
  ASSERT_FALSE(loop.empty());
  int blue = 0;
  for (int y = 0; y < loop.rows; ++y) {
    for (int x = 0; x < loop.cols; ++x) {
      const cv::Vec3b p = loop.at<cv::Vec3b>(y, x);
      blue += p[0] > 180 && p[1] > 70 && p[1] < 130 && p[2] < 70;
    }
  }
  EXPECT_GT(blue, 500) << "the 150 mm loop is not drawn";
}

TEST(CyclesCli, NoOnsetOnTheUndeformedColumn) {
  sim::SimConfig config = sim::Preset("undeformed");
  config.frames = 8;
  config.calibration_images = false;
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  const fs::path source = testing::CachedSimRecord("cycles-undeformed-8", config);
  testing::CopyTree(source, rec);
  fs::create_directories(rec / "results");
  fs::copy_file(source.parent_path() / "rec.truth" / "calibration.yaml",
                rec / "results" / "calibration.yaml");
  Process(rec);
  const auto r = testing::RunTubescope({"export", rec.string(), "--frames-csv", (tmp / "f.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::printf("%s", r.out.c_str());
  EXPECT_NE(r.out.find("no bulge onset"), std::string::npos) << r.out;
  const CsvTable f = CsvTable::Read(tmp / "f.csv");
  for (const CsvTable::Row& row : f.rows()) {
    EXPECT_EQ(f.Integer(row, f.Column("bulge_onset")), 0);
    EXPECT_LT(f.Number(row, f.Column("bulge_amplitude_mm")), 0.3);  // no bulge: noise only
  }
}

}  // namespace
}  // namespace tubescope
