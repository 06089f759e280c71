// Four Aravis GigE Vision fake cameras on loopback (127.0.0.1-4) serving the simulated rig's
// images, for the live acquisition tests. Addresses 127.0.0.2-4 are added to `lo` (root, as
// in CI) when missing and removed again by the fixture; the tests hold the ctest resource
// lock `gige_loopback` so two test processes never serve cameras at once.
#pragma once

#include <sys/types.h>

#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "acquisition/live/fake_camera.h"
#include "acquisition/live/loopback_addresses.h"

namespace tubescope::testing {

using tubescope::LoopbackAddresses;

// The simulated record (default preset, 1 frame, no calibration views) with a rig.yaml whose
// acquisition section matches the fake cameras (1600 x 1200, short timeouts).
struct LiveRig {
  std::filesystem::path sim_record;           // cached, read-only
  std::filesystem::path rig_yaml;             // in `dir`
  std::map<std::string, cv::Mat> images;      // camera id -> frame 0's image
  std::map<std::string, std::string> serial;  // camera id -> serial
};
LiveRig MakeLiveRig(const std::filesystem::path& dir, double timeout_s = 1.0);

std::string AddressOf(int camera_index);  // 127.0.0.(index + 1)

// Starts argv (argv[0] a path) in the background with stdout and stderr into `log`; returns
// its pid, 0 when it could not be started.
pid_t SpawnLogged(const std::vector<std::string>& argv, const std::filesystem::path& log);

// `tubescope fake-cameras --record RECORD` in the background (stdout and stderr into `log`),
// waited for until it prints its rig.yaml block (the cameras listen); stopped with SIGINT when
// destroyed.
class ServedRecord {
 public:
  ServedRecord(const std::filesystem::path& record, const std::filesystem::path& log);
  ~ServedRecord();
  ServedRecord(const ServedRecord&) = delete;
  ServedRecord& operator=(const ServedRecord&) = delete;
  bool ready() const;  // started and listening
  std::string log() const;

 private:
  pid_t pid_ = 0;
  std::filesystem::path log_;
};

}  // namespace tubescope::testing
