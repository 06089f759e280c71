#include "tests/fuzz/fuzz_targets.h"

#include <unistd.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "analysis/cloud/cloud_io.h"
#include "analysis/surface/surface_mesh.h"
#include "calibration/calibration.h"
#include "calibration/image_io.h"
#include "core/database/database.h"
#include "core/database/run_store.h"
#include "core/record/load_history.h"
#include "core/record/rig.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "registration/pcf.h"

namespace tubescope::fuzz {
namespace {

namespace fs = std::filesystem;

// A folder of this process for the inputs the parsers read from files.
const fs::path& Scratch() {
  static const fs::path dir = [] {
    std::string templ = (fs::temp_directory_path() / "tubescope-fuzz.XXXXXX").string();
    if (!mkdtemp(templ.data())) std::abort();
    return fs::path(templ);
  }();
  return dir;
}

fs::path Write(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const fs::path file = Scratch() / name;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return file;
}

// A valid rig for the record-level parsers (the hand-made record's).
constexpr const char* kRig = R"(%YAML:1.0
---
units: mm
cameras:
   - { id: cam0, pair: A, side: left,  serial: "SIM-0" }
   - { id: cam1, pair: A, side: right, serial: "SIM-1" }
   - { id: cam2, pair: B, side: left,  serial: "SIM-2" }
   - { id: cam3, pair: B, side: right, serial: "SIM-3" }
board: { type: chessboard, cols: 9, rows: 6, square_mm: 25.0 }
specimen:
   nominal_diameter_mm: 203.0
   up_world: [ 0., -1., 0. ]
   base_point_world: [ 0., 0., 0. ]
   sections_mm: [ 150., 450. ]
   roi_world: { min: [ -250., -700., -150. ], max: [ 250., 50., 350. ] }
lasers:
   axis_world: [ 1., 0., 0. ]
)";

const fs::path& Record() {
  static const fs::path root = [] {
    const fs::path r = Scratch() / "record";
    fs::create_directories(r / "frames");
    fs::create_directories(r / "reference");
    std::ofstream(r / "rig.yaml") << kRig;
    return r;
  }();
  return root;
}

template <typename F>
void Guard(F&& parse) {
  try {
    parse();
  } catch (const Error&) {
    // refused with a one-line error: the expected outcome for bad input
  }
}

void RigTarget(const std::uint8_t* d, std::size_t n) {
  Guard([&] { Rig::Parse(std::string(reinterpret_cast<const char*>(d), n), "fuzz/rig.yaml"); });
}

void CalibrationTarget(const std::uint8_t* d, std::size_t n) {
  const fs::path f = Write("calibration.yaml", d, n);
  Guard([&] { Calibration::Load(f); });
}

void IndexCsvTarget(const std::uint8_t* d, std::size_t n) {
  Write("record/frames/index.csv", d, n);
  Guard([&] {
    const TestRecord r = TestRecord::Open(Record());
    r.Frames();
    r.UnindexedFrameDirs();
  });
}

void LaserCsvTarget(const std::uint8_t* d, std::size_t n) {
  Write("record/reference/laser.csv", d, n);
  Guard([&] { TestRecord::Open(Record()).LaserReadings(); });
}

void PcfTarget(const std::uint8_t* d, std::size_t n) {
  const fs::path f = Write("design.pcf", d, n);
  Guard([&] {
    const PcfFile pcf = ReadPcf(f);
    SampleDesign(pcf, {200.});  // coarse: the sampler's limits, not its cost, are under test
  });
}

void PlyMeshTarget(const std::uint8_t* d, std::size_t n) {
  const fs::path f = Write("mesh.ply", d, n);
  Guard([&] { LoadPly(f); });
}

void PlyCloudTarget(const std::uint8_t* d, std::size_t n) {
  const fs::path f = Write("cloud.ply", d, n);
  Guard([&] { ReadCloudFile(f); });
}

void PcdTarget(const std::uint8_t* d, std::size_t n) {
  const fs::path f = Write("cloud.pcd", d, n);
  Guard([&] { ReadCloudFile(f); });
}

void ImageTarget(const std::uint8_t* d, std::size_t n) {
  const fs::path f = Write("image.png", d, n);
  Guard([&] { ReadImage(f, cv::IMREAD_UNCHANGED); });
}

// A loading frame's export, then the join and the offset's estimate on what it gave.
void ControllerLogTarget(const std::uint8_t* d, std::size_t n) {
  const fs::path f = Write("controller.csv", d, n);
  Guard([&] {
    const LoadHistory h = ReadControllerLog(f);
    if (h.samples.empty()) return;
    const double t0 = h.samples.front().time_s, t1 = h.samples.back().time_s;
    std::vector<FrameTime> times;
    std::vector<FrameSignal> signal;
    for (int k = 0; k < 4; ++k) {
      const double t = t0 + (t1 - t0) * k / 3.;
      times.push_back({k, t});
      signal.push_back({t, static_cast<double>(k % 2)});
    }
    JoinFrames(h.samples, 0., times, 1000.);
    EstimateClockOffset(h.samples, signal);
  });
}

void DatabaseTarget(const std::uint8_t* d, std::size_t n) {
  const fs::path f = Write("tubescope.db", d, n);
  std::error_code ec;
  fs::remove(f.string() + "-wal", ec);
  fs::remove(f.string() + "-shm", ec);
  Guard([&] { Database::Inspect(f); });
  Guard([&] {
    auto db = Database::Open(f, {.busy_timeout_ms = 0});
    RunStore runs(*db);
    runs.Frames();
    runs.Runs();
    db->IntegrityCheck();
  });
}

}  // namespace

const std::vector<NamedTarget>& Targets() {
  static const std::vector<NamedTarget> targets = {
      {"rig", "*.yaml", RigTarget},
      {"calibration", "*.yaml", CalibrationTarget},
      {"index_csv", "index.csv", IndexCsvTarget},
      {"laser_csv", "laser.csv", LaserCsvTarget},
      {"pcf", "*.pcf", PcfTarget},
      {"ply_mesh", "*.ply", PlyMeshTarget},
      {"ply_cloud", "*.ply", PlyCloudTarget},
      {"pcd", "*.pcd", PcdTarget},
      {"image", "*.png *.jpg *.pgm", ImageTarget},
      {"database", "*.db", DatabaseTarget},
      {"controller_log", "*controller_log.csv *controller_log.dat", ControllerLogTarget},
  };
  return targets;
}

const NamedTarget* FindTarget(const std::string& name) {
  for (const NamedTarget& t : Targets()) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

}  // namespace tubescope::fuzz
