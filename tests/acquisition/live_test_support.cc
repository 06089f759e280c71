#include "tests/acquisition/live_test_support.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <thread>

#include <fmt/core.h>

#include "acquisition/sim/sim_config.h"
#include "core/record/rig.h"
#include "core/util/subprocess.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

extern char** environ;

namespace tubescope::testing {
namespace fs = std::filesystem;

std::string AddressOf(int i) { return FakeCameraAddress(i); }

pid_t SpawnLogged(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid = 0;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

ServedRecord::ServedRecord(const fs::path& record, const fs::path& log) : log_(log) {
  pid_ = SpawnLogged({TUBESCOPE_BIN, "fake-cameras", "--record", record.string()}, log);
  for (int i = 0; pid_ > 0 && i < 300 && !ready(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

ServedRecord::~ServedRecord() {
  if (pid_ <= 0) return;
  kill(pid_, SIGINT);
  int status = 0;
  waitpid(pid_, &status, 0);
}

bool ServedRecord::ready() const {
  return pid_ > 0 && ReadFile(log_).find("timeout_s") != std::string::npos;
}

std::string ServedRecord::log() const { return ReadFile(log_); }

LiveRig MakeLiveRig(const fs::path& dir, double timeout_s) {
  sim::SimConfig c = sim::Preset("default");
  c.frames = 1;
  c.calibration_images = false;
  LiveRig live;
  live.sim_record = CachedSimRecord("live-1", c);
  Rig rig = Rig::Load(live.sim_record / "rig.yaml");
  rig.acquisition.width = 1600;
  rig.acquisition.height = 1200;
  rig.acquisition.timeout_s = timeout_s;
  rig.acquisition.interval_s = 1.;
  fs::create_directories(dir);
  live.rig_yaml = dir / "rig.yaml";
  rig.Save(live.rig_yaml);
  for (const Camera& cam : rig.cameras) {
    live.images[cam.id] = cv::imread(
        (live.sim_record / "frames" / "000000" / (cam.id + ".png")).string(), cv::IMREAD_UNCHANGED);
    live.serial[cam.id] = cam.serial;
  }
  return live;
}

}  // namespace tubescope::testing
