// The loading history end to end: the simulator's controller log (MTS TestSuite-style
// CSV beside the record, on a clock 12.5 s behind the cameras', force in N) imported with
// `tubescope load-history import --offset`, joined to the frames by `export --frames-csv`:
// every frame's displacement equals the history that swayed the simulated column (bar: 0.05
// mm), the load is the log's, cycles and half-cycles follow the pushes and pulls; a second
// import replaces the first; a bad log is refused with the file, line and unit named and the
// stored import kept.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>

#include "acquisition/sim/sim_rig.h"
#include "core/util/csv.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

TEST(LoadHistoryCli, ImportJoinsTheControllersLogToEveryFrame) {
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  testing::CopyThreeFrameRecordCalibrated(rec);
  const fs::path log = testing::ThreeFrameRecord().string() + ".truth/controller_log.csv";
  const sim::SimConfig config = testing::ThreeFrameConfig();
  ASSERT_TRUE(fs::exists(log)) << log;

  // Two frames processed, so the stagger columns have something to show.
  auto r = testing::RunTubescope(
      {"process", rec.string(), "--frames", "0:1", "--uncertainty-samples", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  r = testing::RunTubescope({"load-history", "import", rec.string(), "--csv", log.string(),
                             "--offset", "-12.5"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("load 'Lateral Force' (N)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 of 3 frames inside the log"), std::string::npos) << r.out;
  r = testing::RunTubescope({"export", rec.string(), "--frames-csv", (tmp / "f.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;

  const CsvTable t = CsvTable::Read(tmp / "f.csv");
  ASSERT_EQ(t.rows().size(), 3u);
  const sim::SimRig truth(config);
  const std::vector<double> force =
      truth.LateralForce({truth.TimestampAt(0), truth.TimestampAt(1), truth.TimestampAt(2)});
  const char* halves[] = {"", "push", "pull"};
  for (const CsvTable::Row& row : t.rows()) {
    const int f = static_cast<int>(t.Integer(row, t.Column("frame")));
    const double want = truth.DeformationAt(f).sway_top_mm;
    EXPECT_NEAR(t.Number(row, t.Column("displacement_mm")), want, 0.05) << "frame " << f;
    // The hysteretic force at the frame's time (the log's 0.1 N and the join's interpolation
    // between samples 0.5 s apart).
    EXPECT_NEAR(t.Number(row, t.Column("load_kN")), force[f], 0.01) << "frame " << f;
    EXPECT_NEAR(t.Number(row, t.Column("drift_ratio")), want / config.specimen_height_mm, 1e-5);
    EXPECT_EQ(t.Integer(row, t.Column("cycle")), 1);
    EXPECT_EQ(row.cells.at(t.Column("half_cycle")), halves[f]) << "frame " << f;
    EXPECT_EQ(t.Integer(row, t.Column("peak")), f > 0 ? 1 : 0);
    const std::string px = row.cells.at(t.Column("stagger_B_px_mm"));
    EXPECT_EQ(px.empty(), f == 2) << "frame " << f << " processed: " << (f < 2);
  }

  // A second import (a wrong offset, as a user might try) replaces the first.
  r = testing::RunTubescope({"load-history", "import", rec.string(), "--csv", log.string(),
                             "--offset", "17.5"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  ASSERT_EQ(testing::RunTubescope({"export", rec.string(), "--frames-csv", (tmp / "g.csv").string()}).exit_code, 0);
  const CsvTable g = CsvTable::Read(tmp / "g.csv");
  // Frame 1 at 60 s is the controller's 42.5 s: 30 s before the cameras' first peak.
  EXPECT_NEAR(g.Number(g.rows()[1], g.Column("displacement_mm")), truth.DisplacementAt(30.), 0.05);

  // A bad log is refused before anything is written: the stored import stays.
  std::ofstream(tmp / "bad.csv") << "Time,Displacement,Load\ns,mm,kgf\n0,0,0\n1,1,1\n";
  r = testing::RunTubescope({"load-history", "import", rec.string(), "--csv",
                             (tmp / "bad.csv").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.csv:2: column 'Load': unknown load unit 'kgf'"), std::string::npos)
      << r.err;
  ASSERT_EQ(testing::RunTubescope({"export", rec.string(), "--frames-csv", (tmp / "h.csv").string()}).exit_code, 0);
  EXPECT_EQ(testing::ReadFile(tmp / "h.csv"), testing::ReadFile(tmp / "g.csv"));

  // --sync auto: the offset from the top sway the cameras measured (every frame processed).
  r = testing::RunTubescope({"load-history", "import", rec.string(), "--csv", log.string(),
                             "--sync", "auto"});
  EXPECT_NE(r.exit_code, 0);  // two processed frames are too few
  EXPECT_NE(r.err.find("needs at least 3 measured frames"), std::string::npos) << r.err;
  ASSERT_EQ(testing::RunTubescope({"process", rec.string(), "--frames", "2", "--uncertainty-samples", "0"}).exit_code, 0);
  r = testing::RunTubescope({"load-history", "import", rec.string(), "--csv", log.string(),
                             "--sync", "auto"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::printf("%s", r.out.c_str());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("clock offset ([-+0-9.]+) s"))) << r.out;
  EXPECT_NEAR(std::stod(m[1]), config.controller_offset_s, config.interval_s) << r.out;  // the bar
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("correlation ([0-9.]+) over 3 frames"))) << r.out;
  EXPECT_GT(std::stod(m[1]), 0.99) << r.out;
  EXPECT_EQ(r.out.find("AMBIGUOUS"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace tubescope
