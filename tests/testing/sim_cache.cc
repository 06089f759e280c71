#include "tests/testing/sim_cache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fmt/core.h>

#include <sstream>

#include "acquisition/sim/simulate_record.h"
#include "core/util/checksum.h"
#include "core/util/error.h"
#include "tests/testing/temp_dir.h"

namespace tubescope::testing {
namespace fs = std::filesystem;
namespace {

// The simulator's own inputs: the bytes of the libraries that render and every parameter of
// the config (DescribeConfig), so a change to either renders afresh and nothing else does.
std::string CacheKey(const sim::SimConfig& config) {
  std::uint64_t h = Fnv1a64(sim::DescribeConfig(config));
  std::stringstream libs(TUBESCOPE_SIM_LIBS);
  std::string lib;
  while (std::getline(libs, lib, '|')) h = Fnv1a64(FileChecksum(lib), h);
  return Hex64(h);
}

}  // namespace

fs::path CachedFolder(const std::string& name, const std::string& key,
                      const std::function<void(const fs::path&)>& make) {
  const fs::path cache = fs::path(TUBESCOPE_TEST_CACHE_DIR);
  fs::create_directories(cache);
  const fs::path dir = cache / fmt::format("{}-{}", name, key);
  // One process makes it, the others wait on the lock.
  const fs::path lock_file = cache / (name + ".lock");
  const int fd = open(lock_file.c_str(), O_CREAT | O_RDWR, 0644);
  if (fd < 0) throw Error("cannot open " + lock_file.string());
  flock(fd, LOCK_EX);
  std::error_code ec;
  if (!fs::exists(dir / "complete", ec)) {
    fs::remove_all(dir, ec);
    const fs::path tmp = cache / (name + ".tmp");
    fs::remove_all(tmp, ec);
    fs::create_directories(tmp);
    try {
      make(tmp);
    } catch (...) {
      flock(fd, LOCK_UN);
      close(fd);
      throw;
    }
    std::FILE* f = std::fopen((tmp / "complete").c_str(), "w");
    if (f) std::fclose(f);
    fs::rename(tmp, dir);
  }
  flock(fd, LOCK_UN);
  close(fd);
  return dir;
}

fs::path CachedSimRecord(const std::string& name, const sim::SimConfig& config) {
  return CachedFolder(name, CacheKey(config),
                      [&](const fs::path& dir) {
                        sim::SimulateRecord(config, dir / "rec", dir / "rec.truth");
                      }) /
         "rec";
}

namespace {

// The default preset's first `frames` frames, pair B shifted from `shift_from`, no calibration
// views.
sim::SimConfig DefaultFrames(int frames, int shift_from) {
  sim::SimConfig c = sim::Preset("default");
  c.frames = frames;
  c.shift_from_frame = shift_from;
  c.calibration_images = false;
  return c;
}

}  // namespace

sim::SimConfig ThreeFrameConfig() { return DefaultFrames(3, 1); }

fs::path ThreeFrameRecord() { return CachedSimRecord("process-cli-3", ThreeFrameConfig()); }

namespace {

void CopyCalibrated(const fs::path& source, const fs::path& dest) {
  CopyTree(source, dest);
  fs::create_directories(dest / "results");
  fs::copy_file(source.parent_path() / "rec.truth" / "calibration.yaml",
                dest / "results" / "calibration.yaml");
}

}  // namespace

void CopyThreeFrameRecordCalibrated(const fs::path& dest) { CopyCalibrated(ThreeFrameRecord(), dest); }

sim::SimConfig SixFrameConfig() { return DefaultFrames(6, 3); }

fs::path SixFrameRecord() { return CachedSimRecord("cluster-6", SixFrameConfig()); }

void CopySixFrameRecordCalibrated(const fs::path& dest) { CopyCalibrated(SixFrameRecord(), dest); }

sim::SimConfig BucklingConfig() {
  sim::SimConfig c = sim::Preset("buckling");
  c.calibration_images = false;
  return c;
}

fs::path BucklingRecord() { return CachedSimRecord("buckling-12", BucklingConfig()); }

void CopyBucklingRecordCalibrated(const fs::path& dest) { CopyCalibrated(BucklingRecord(), dest); }

sim::SimConfig FlakingConfig() {
  sim::SimConfig c = sim::Preset("flaking");
  c.frames = 5;
  c.flaking_per_frame = 0.15;
  c.shift_from_frame = -1;
  c.shift_mm.setZero();
  c.calibration_images = false;
  return c;
}

void CopyFlakingRecordCalibrated(const fs::path& dest) {
  CopyCalibrated(CachedSimRecord("flaking-5", FlakingConfig()), dest);
}

}  // namespace tubescope::testing
