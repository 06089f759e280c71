// The loading frame's log: controller exports as they come, in the two layouts of
// docs/load-history.md (MTS TestSuite's CSV export: title lines, quoted header, units row; MTS
// 793 MPT's data file: its MTS793|... first line naming separator and decimal sign) and a
// European one (semicolon, decimal comma, units in the header), units converted, clear errors;
// the join to frames; the store's replacement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/database/load_history_store.h"
#include "core/record/load_history.h"
#include "core/util/error.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

std::filesystem::path Write(const testing::TempDir& dir, const std::string& name,
                            const std::string& text) {
  const auto file = dir.path() / name;
  std::ofstream(file, std::ios::binary) << text;
  return file;
}

std::string ErrorOf(const std::filesystem::path& file, const LoadColumns& c = {}) {
  try {
    ReadControllerLog(file, c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(LoadHistory, ReadsAnMtsTestSuiteCsvExport) {
  testing::TempDir dir;
  const auto file = Write(dir, "run1.csv",
                          "\xEF\xBB\xBF\"Test Run Name:\",\"Run 1\"\r\n"
                          "\"Date:\",\"2026-12-18\"\r\n\r\n"
                          "\"Time\",\"Axial Displacement\",\"Axial Force\",\"Axial Count\"\r\n"
                          "\"sec\",\"mm\",\"N\",\"cycles\"\r\n"
                          "\"0.000\",\"0.000\",\"0.0\",\"1\"\r\n"
                          "\"0.500\",\"1.250\",\"1875.0\",\"1\"\r\n"
                          "\"1.000\",\"-2.500\",\"-3750.0\",\"2\"\r\n");
  const LoadHistory h = ReadControllerLog(file);
  EXPECT_EQ(h.layout, "table");
  EXPECT_EQ(h.title,
            (std::vector<std::string>{"\"Test Run Name:\",\"Run 1\"", "\"Date:\",\"2026-12-18\""}));
  EXPECT_EQ(h.time_column, "Time");
  EXPECT_EQ(h.displacement_column, "Axial Displacement");
  EXPECT_EQ(h.load_column, "Axial Force");
  EXPECT_EQ(h.cycle_column, "Axial Count");
  EXPECT_EQ(h.load_unit, "N");
  ASSERT_EQ(h.samples.size(), 3u);
  EXPECT_DOUBLE_EQ(h.samples[1].displacement_mm, 1.25);
  EXPECT_DOUBLE_EQ(*h.samples[1].load_kN, 1.875);  // N -> kN
  EXPECT_EQ(*h.samples[2].cycle, 2);
}

TEST(LoadHistory, ReadsAnMts793DataFileWithTabsDecimalCommaInchesAndPounds) {
  testing::TempDir dir;
  const auto file = Write(dir, "specimen.dat",
                          "MTS793|MPT|ENU|1|2|,|/|:|1|0|0|A\n"
                          "Data Acquisition 1\tTime: 0,0 Sec\n"
                          "Station Name:\tcolumn-rig\n"
                          "\n"
                          "Time\tLateral Disp\tLateral Load\n"
                          "Sec\tin\tlbf\n"
                          "0,0\t0,0\t0,0\n"
                          "0,5\t0,1\t1000\n"
                          "1,0\t-0,2\t-2000\n");
  const LoadHistory h = ReadControllerLog(file);
  EXPECT_EQ(h.layout, "mts793");
  EXPECT_EQ(h.title.size(), 2u);
  EXPECT_EQ(h.time_unit, "Sec");
  ASSERT_EQ(h.samples.size(), 3u);
  EXPECT_DOUBLE_EQ(h.samples[1].time_s, 0.5);
  EXPECT_NEAR(h.samples[1].displacement_mm, 2.54, 1e-12);     // in -> mm
  EXPECT_NEAR(*h.samples[2].load_kN, -8.896443230521, 1e-9);  // lbf -> kN
  EXPECT_FALSE(h.samples[0].cycle.has_value());
}

TEST(LoadHistory, ReadsSemicolonsDecimalCommasAndUnitsInTheHeaderByIndex) {
  testing::TempDir dir;
  const auto file = Write(dir, "export.txt",
                          "Prüfung: Stütze 3\n"
                          "Zeit [min];Weg [cm];Kraft (kN)\n"
                          "0,0;0,00;0,0\n"
                          "0,5;0,25;3,75\n");
  // German names match no keyword: the columns by 1-based index.
  EXPECT_NE(ErrorOf(file).find("no time column found"), std::string::npos) << ErrorOf(file);
  const LoadHistory h = ReadControllerLog(file, {"1", "2", "3", ""});
  EXPECT_EQ(h.time_column, "Zeit");
  EXPECT_EQ(h.time_unit, "min");
  ASSERT_EQ(h.samples.size(), 2u);
  EXPECT_DOUBLE_EQ(h.samples[1].time_s, 30.);           // min -> s
  EXPECT_DOUBLE_EQ(h.samples[1].displacement_mm, 2.5);  // cm -> mm
  EXPECT_DOUBLE_EQ(*h.samples[1].load_kN, 3.75);
}

TEST(LoadHistory, BadInputNamesTheFileLineColumnAndWhatWasExpected) {
  testing::TempDir dir;
  const auto unit = Write(dir, "unit.csv", "Time,Displacement,Load\ns,mm,kgf\n0,0,0\n1,1,1\n");
  const std::string u = ErrorOf(unit);
  EXPECT_NE(u.find("unit.csv:2: column 'Load': unknown load unit 'kgf'"), std::string::npos) << u;
  const auto back = Write(dir, "back.csv", "Time,Displacement\n0,0\n2,1\n1,2\n");
  const std::string b = ErrorOf(back);
  EXPECT_NE(b.find("back.csv:4: time goes backwards"), std::string::npos) << b;
  const auto named = Write(dir, "named.csv", "Time,Stroke\n0,0\n1,1\n");
  const std::string n = ErrorOf(named, {"", "Position", "", ""});
  EXPECT_NE(n.find("--displacement 'Position': no such column (columns: 1='Time', 2='Stroke')"),
            std::string::npos)
      << n;
  // An MTS793 first line names the separators but the data may still be missing (this once
  // crashed the reader: tests/fuzz/regressions/controller_log/).
  const auto header_only =
      Write(dir, "header.dat", "MTS793|MPT|ENU|1|2|,|/|:|1|0|0|A\nTime\tDisp\n");
  EXPECT_NE(ErrorOf(header_only)
                .find("header.dat: no data found: expected rows of numbers separated by tabs"),
            std::string::npos)
      << ErrorOf(header_only);
  const auto empty = Write(dir, "empty.csv", "just a title\n");
  EXPECT_NE(ErrorOf(empty).find("no data found"), std::string::npos) << ErrorOf(empty);
}

TEST(LoadHistory, FramesGetLoadCycleHalfAndPeaks) {
  // A triangle history with growing peaks, no cycle column: +5 at 10 s, -10 at 20 s, +15 at
  // 30 s; the cameras' clock 2 s ahead of the controller's (offset +2).
  std::vector<LoadSample> s;
  for (int i = 0; i <= 40; ++i) {
    const double t = i;
    const double d = t <= 10   ? 0.5 * t
                     : t <= 20 ? 5. - 1.5 * (t - 10)
                     : t <= 30 ? -10. + 2.5 * (t - 20)
                               : 15.;
    s.push_back({t, d, 2. * d, std::nullopt});
  }
  const std::vector<FrameTime> frames = {{0, 2.}, {1, 12.}, {2, 17.}, {3, 22.}, {4, 32.}, {5, 50.}};
  const auto j = JoinFrames(s, 2., frames, 1000.);
  ASSERT_EQ(j.size(), 6u);
  EXPECT_DOUBLE_EQ(j[1].displacement_mm, 5.);
  EXPECT_DOUBLE_EQ(*j[1].load_kN, 10.);
  EXPECT_DOUBLE_EQ(j[1].drift_ratio, 0.005);
  EXPECT_EQ(j[1].half, "push");
  EXPECT_EQ(j[2].half, "pull");  // 15 s: 5 - 7.5 = -2.5
  EXPECT_EQ(j[3].half, "pull");
  EXPECT_EQ(j[4].cycle, 2);  // past the pull -> push turn
  EXPECT_EQ(j[1].cycle, 1);
  EXPECT_TRUE(j[1].peak);
  EXPECT_FALSE(j[2].peak);
  EXPECT_TRUE(j[3].peak);  // -10, the pull half's largest
  EXPECT_TRUE(j[4].peak);
  EXPECT_EQ(j[0].half, "");   // within the dead band
  EXPECT_FALSE(j[5].in_log);  // 48 s on the controller: after its last sample
}

// --sync auto's estimate on a cyclic history with growing peaks, every frame at a peak (as the
// simulator's): a measured sway 0.4 x the displacement with 0.05 mm noise finds the offset
// within a second; too few frames is a reason, not a guess.
TEST(LoadHistory, ClockOffsetFromTheMeasuredMotion) {
  const double interval = 60., truth = -12.5;
  auto peak = [](int k) { return 1.5 * k * (k % 2 ? 1. : -1.); };
  auto history = [&](double t) {  // on the cameras' clock
    if (t <= 0.) return 0.;
    const int k = std::min(10, static_cast<int>(t / interval));
    const double w = std::min(1., (t - k * interval) / interval);
    return (1. - w) * peak(k) + w * peak(k + 1);
  };
  std::vector<LoadSample> s;
  for (double t = 0.; t <= 720.; t += 0.5)
    s.push_back({t, history(t + truth), std::nullopt, std::nullopt});
  std::vector<FrameSignal> frames;
  for (int k = 0; k < 12; ++k) {
    frames.push_back({k * interval, 0.4 * history(k * interval) + 0.05 * ((k * 7) % 5 - 2) / 2.});
  }
  const OffsetEstimate e = EstimateClockOffset(s, frames);
  ASSERT_TRUE(e.ok) << e.message;
  std::printf(
      "offset %+.3f s (truth %+.1f), correlation %.5f, within 0.01: %+.2f..%+.2f s, "
      "runner-up %.4f at %+.1f s\n",
      e.offset_s, truth, e.correlation, e.low_s, e.high_s, e.runner_up_correlation,
      e.runner_up_offset_s);
  EXPECT_NEAR(e.offset_s, truth, 1.);
  EXPECT_GT(e.correlation, 0.99);
  // Determined, not ambiguous: one cycle on (120 s) the growing peaks correlate 0.992, but their
  // misfit 1 - r^2 is far above the best's.
  EXPECT_GT((1. - std::pow(e.runner_up_correlation, 2)) / (1. - std::pow(e.correlation, 2)), 4.);
  EXPECT_LE(e.low_s, e.offset_s);
  EXPECT_GE(e.high_s, e.offset_s);
  const OffsetEstimate few = EstimateClockOffset(s, {frames[0], frames[1]});
  EXPECT_FALSE(few.ok);
  EXPECT_NE(few.message.find("at least 3"), std::string::npos) << few.message;
}

TEST(LoadHistory, StoreReplacesTheEarlierImport) {
  testing::TempDir dir;
  auto db = Database::Open(dir.path() / "t.db");
  LoadHistoryStore store(*db);
  EXPECT_FALSE(store.Load().has_value());
  StoredLoadHistory a;
  a.history.source = "a.csv";
  a.history.layout = "table";
  a.history.title = {"line one", "line two"};
  a.history.time_column = "Time";
  a.history.displacement_column = "Disp";
  a.history.samples = {{0., 0., 1., 1}, {1., 2., std::nullopt, std::nullopt}};
  a.offset_s = -3.;
  store.Replace(a, std::nullopt);
  StoredLoadHistory b = a;
  b.history.source = "b.csv";
  b.history.samples.resize(1);
  b.offset_s = 4.;
  store.Replace(b, std::nullopt);
  const auto back = store.Load();
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->history.source, "b.csv");
  EXPECT_EQ(back->history.title, a.history.title);
  EXPECT_DOUBLE_EQ(back->offset_s, 4.);
  ASSERT_EQ(back->history.samples.size(), 1u);
  EXPECT_DOUBLE_EQ(*back->history.samples[0].load_kN, 1.);
  EXPECT_EQ(*back->history.samples[0].cycle, 1);
}

}  // namespace
}  // namespace tubescope
