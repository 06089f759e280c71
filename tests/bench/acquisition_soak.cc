// Soak bench of live acquisition: four Aravis fake GigE Vision cameras on loopback
// serving the simulated rig's 1600 x 1200 Mono8 images, `RecordShots` at one shot per second
// for --minutes (default 10). Prints the shots, lost / incomplete / late shots, CPU use and
// per-camera statistics. Needs root (adds 127.0.0.2-4 to lo). Not in the default test run:
// `ctest -L soak` or build/tests/bench/tubescope_acquisition_soak [--minutes M].
#include <sys/resource.h>
#include <CLI/CLI.hpp>

#include <atomic>
#include <cstdio>
#include <thread>

#include "acquisition/live/fake_camera.h"
#include "acquisition/live/shot_recorder.h"
#include "core/record/rig.h"
#include "tests/acquisition/live_test_support.h"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace tubescope;
  CLI::App app("Live acquisition soak: 4 fake GigE cameras, 1600x1200 Mono8");
  double minutes = 10., interval = 1.;
  std::string dir = (fs::temp_directory_path() / "tubescope_acquisition_soak").string();
  bool check = false;
  app.add_option("--minutes", minutes, "Duration");
  app.add_option("--interval", interval, "Seconds between shots");
  app.add_option("--dir", dir, "Work folder (replaced)");
  app.add_flag("--check", check, "Exit 1 unless every shot is complete and none is late");
  CLI11_PARSE(app, argc, argv);

  fs::remove_all(dir);
  testing::LoopbackAddresses addresses({"127.0.0.2", "127.0.0.3", "127.0.0.4"});
  if (!addresses.error().empty()) {
    std::fprintf(stderr, "%s\n", addresses.error().c_str());
    return 2;
  }
  const testing::LiveRig live = testing::MakeLiveRig(dir, 2.0);
  const Rig rig = Rig::Load(live.rig_yaml);
  std::vector<std::unique_ptr<FakeGigECamera>> fakes;
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    fakes.push_back(std::make_unique<FakeGigECamera>(testing::AddressOf(static_cast<int>(i)),
                                                     rig.cameras[i].serial));
    fakes.back()->SetImage(live.images.at(rig.cameras[i].id));
  }
  const fs::path rec = fs::path(dir) / "rec";
  PrepareRecordForAcquisition(rec, live.rig_yaml);
  RecorderOptions o;
  o.interval_s = interval;
  o.count = static_cast<int>(minutes * 60. / interval);
  double worst_skew = 0.;
  const RecorderSummary s = RecordShots(rec, AravisCameraFactory(), o, [&](const ShotResult& r) {
    worst_skew = std::max(worst_skew, r.skew_ms);
    if (r.frame % 60 == 0 || !r.missing.empty() || r.late) {
      std::printf("shot %d t=%.0fs %d/%d skew %.1f ms%s%s\n", r.frame, r.timestamp_s, r.cameras_ok,
                  r.cameras_expected, r.skew_ms, r.late ? " LATE" : "",
                  r.missing.empty() ? "" : " INCOMPLETE");
      std::fflush(stdout);
    }
  });
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const int asked = o.count;
  std::printf("\n| item | value |\n|---|---|\n");
  std::printf("| shots asked / taken | %d / %d |\n", asked, s.shots);
  std::printf("| complete / incomplete / late | %d / %d / %d |\n", s.complete, s.incomplete,
              s.late);
  std::printf("| lost shots (asked - complete) | %d |\n", asked - s.complete);
  std::printf("| duration | %.1f s |\n", s.seconds);
  std::printf(
      "| CPU (recorder process, incl. the 4 fake cameras) | %.1f s = %.0f %% of one core |\n",
      s.cpu_seconds, 100. * s.cpu_seconds / s.seconds);
  std::printf("| peak RSS | %.0f MiB |\n", u.ru_maxrss / 1024.);
  std::printf("| worst arrival skew | %.1f ms |\n", worst_skew);
  for (const CameraStatsRow& c : s.cameras) {
    std::printf("| %s | %lld ok, %lld failed, %.2f MB/s, max skew %.1f ms |\n", c.camera.c_str(),
                static_cast<long long>(c.shots_ok), static_cast<long long>(c.failures),
                c.bandwidth_mb_s(), c.max_skew_ms);
  }
  return check && (s.complete != asked || s.late > 0) ? 1 : 0;
}
