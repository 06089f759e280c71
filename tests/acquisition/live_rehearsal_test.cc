// The whole live path on simulated images over real GVCP/GVSP: `tubescope
// fake-cameras` serves a simulated record through four fake cameras, `tubescope monitor`
// takes 20 shots at 1 s and measures them on its processing thread. Every shot must be taken
// on schedule and complete, every shot measured by the end, and the diameters within issue
// 5's bar of the simulator's truth for the frame each shot showed.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <regex>
#include <thread>

#include <fmt/core.h>

#include "acquisition/sim/sim_rig.h"
#include "analysis/fields/frame_field.h"
#include "analysis/results/field_store.h"
#include "analysis/results/result_store.h"
#include "core/database/event_store.h"
#include "core/database/run_store.h"
#include "core/record/rig.h"
#include "core/record/test_record.h"
#include "tests/acquisition/live_test_support.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {
namespace fs = std::filesystem;

// Every shot's displacement and strain field, from shot 0 on; shot 3 showed shot 0's images
// again: no point moved (to the matcher's convergence, 1e-3 px, from shot 2's seeds).
void CheckShotFields(const std::string& out, Database& db, const fs::path& rec) {
  EXPECT_NE(out.find(" followed, peak hoop "), std::string::npos) << out;
  const std::vector<FieldFrameRow> fields = FieldStore(db).Frames();
  EXPECT_EQ(fields.size(), 20u);
  for (const FieldFrameRow& f : fields) {
    EXPECT_EQ(f.reference_frame, 0);
    EXPECT_GE(f.followed, 0.9 * f.points) << "shot " << f.frame;
    if (f.frame != 3) continue;
    const FrameField same = ReadFieldFile(rec / "results" / f.path);
    int followed = 0;
    for (const FieldPoint& p : same.points) {
      if (!p.followed()) continue;
      ++followed;
      EXPECT_LT(std::abs(p.u_radial_mm) + std::abs(p.u_tangential_mm) + std::abs(p.u_axial_mm),
                1e-3)
          << "point " << p.id;
    }
    EXPECT_GT(followed, 1000);
  }
}

// Each measured shot's line carries the rig's gauges; shot 3 showed shot 0's images again, so a
// gauge that reads there reads zero within its sigma (and some gauge reads there).
void CheckShotGauges(const std::string& out) {
  const auto at = out.find("  frame 3");
  ASSERT_NE(at, std::string::npos) << out;
  const std::string line = out.substr(at, out.find('\n', at) - at);
  std::printf("%s\n", line.c_str());
  const std::regex reading("  (G[0-9]+) (-?[0-9]+) ± ([0-9]+) µε");
  int read = 0;
  for (std::sregex_iterator it(line.begin(), line.end(), reading), end; it != end; ++it) {
    EXPECT_LE(std::abs(std::stod((*it)[2])), 3. * std::stod((*it)[3]) + 5.) << (*it)[0];
    ++read;
  }
  EXPECT_GE(read, 1) << line;
  int named = 0;  // every gauge, with a value or without
  for (std::size_t k = line.find("  G"); k != std::string::npos; k = line.find("  G", k + 1))
    ++named;
  EXPECT_EQ(named, 8) << line;
}

TEST(LiveRehearsal, FakeCamerasServeARecordAndMonitorMeasuresEveryShotOnSchedule) {
  const fs::path source = testing::ThreeFrameRecord();
  testing::TempDir tmp;

  // fake-cameras in the background; it prints the rig.yaml block once the cameras listen.
  auto served = std::make_unique<testing::ServedRecord>(source, tmp / "fake-cameras.log");
  ASSERT_NE(served->log().find("trigger: software"), std::string::npos) << served->log();

  Rig rig = Rig::Load(source / "rig.yaml");
  rig.acquisition.width = 1600;
  rig.acquisition.height = 1200;
  rig.acquisition.timeout_s = 2.;
  rig.acquisition.interval_s = 1.;
  // Virtual hoop gauges every 45 degrees at 250 mm: monitor prints each shot's readings.
  const double h = 250.;
  for (int a = 0; a < 360; a += 45) rig.gauges.push_back(fmt::format("G{}:{}:{}:hoop:40", a, h, a));
  const fs::path rig_yaml = tmp / "rig.yaml", rec = tmp / "rec";
  rig.Save(rig_yaml);
  fs::create_directories(rec / "results");
  fs::create_directories(rec / "frames");
  fs::copy_file(rig_yaml, rec / "rig.yaml");
  fs::copy_file(source.parent_path() / "rec.truth" / "calibration.yaml",
                rec / "results" / "calibration.yaml");

  const auto r = testing::RunTubescope({"monitor", "--rig", rig_yaml.string(), "--out",
                                        rec.string(), "--count", "20", "--interval", "1"});
  served.reset();
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* line : {"shot start after its tick", "shots measured"}) {
    const auto at = r.out.find(line);
    if (at != std::string::npos)
      std::printf("%s\n", r.out.substr(at, r.out.find('\n', at) - at).c_str());
  }

  // On schedule: the shots' start after their tick (printed by monitor).
  std::smatch m;
  const std::regex jitter("median ([0-9.]+) ms, p99 ([0-9.]+) ms, max ([0-9.]+) ms");
  ASSERT_TRUE(std::regex_search(r.out, m, jitter)) << r.out;
  EXPECT_LE(std::stod(m[2]), 50.) << "p99 start delay";
  EXPECT_NE(r.out.find("20 shots (20 complete, 0 incomplete, 0 late"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("20 shots measured"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 failed, 0 left pending"), std::string::npos) << r.out;

  // Every shot measured; shot n showed the record's frame n % 3: the accuracy bar per section.
  auto db = Database::Open(rec / "results" / "tubescope.db");
  EXPECT_EQ(RunStore(*db).CountFrames().done, 20);
  const sim::SimRig truth(testing::ThreeFrameConfig());
  int checked = 0;
  for (const Measurement& mm : ResultStore(*db).Measurements()) {
    if (mm.method != Method::kCorrected || mm.estimator != Estimator::kMesh) continue;
    const double want = truth.SpecimenAt(mm.frame % 3).WidthAlongX(mm.height_mm);
    EXPECT_NEAR(mm.diameter_mm, want, 1.0) << "shot " << mm.frame << " h " << mm.height_mm;
    ++checked;
  }
  EXPECT_EQ(checked, 20 * static_cast<int>(rig.specimen.sections_mm.size()));

  CheckShotFields(r.out, *db, rec);
  CheckShotGauges(r.out);

  // The served record's pair B is knocked 4 mm from its frame 1 on (frames 0, 1, 2 looping):
  // monitor prints the drift alarm and stores it in the event log.
  EXPECT_NE(r.out.find("ALARM pair B has moved"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ALARM pair B jumped"), std::string::npos) << r.out;
  int moved = 0, jumps = 0;
  for (const Event& e : EventStore(*db).Events()) {
    if (e.kind != EventKind::kAlarm) continue;
    EXPECT_EQ(e.pair, "B");
    moved += e.message.find("since calibration") != std::string::npos;
    jumps += e.message.find("jumped") != std::string::npos;
  }
  EXPECT_GE(moved, 1);
  EXPECT_GE(jumps, 2);
}

}  // namespace
}  // namespace tubescope
