// The bad-input suite: damaged or wrong versions of every file of a record and wrong
// arguments to every command, each run through the real `tubescope` binary on a copy of a
// processed record. Every case asserts the exit code, one error line naming the culprit, that
// the record's inputs are unchanged, and that the earlier results (measurements, meshes) are
// all still there.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fmt/core.h>

#include <functional>
#include <map>
#include <sstream>

#include "acquisition/sim/sim_config.h"
#include "analysis/results/result_store.h"
#include "core/database/run_store.h"
#include "core/util/checksum.h"
#include "core/util/error.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;
using Args = std::vector<std::string>;

enum class Where { kStderr, kStdout };  // the error line, or a FAILED frame line (exit 3)

struct Case;
void PrintTo(const Case& c, std::ostream* os);

struct Case {
  std::string name;
  // Mutates the copy of the record (`rec`); `tmp` is a scratch folder of the case.
  std::function<void(const fs::path& rec, const fs::path& tmp)> setup;
  std::function<Args(const fs::path& rec, const fs::path& tmp)> args;
  int exit_code = 1;
  std::string message;  // must appear in the one error line
  Where where = Where::kStderr;
  bool calibration_record = false;  // start from the record with calibration views
  bool results_replaced = false;    // the case damages the database itself
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

void Write(const fs::path& f, const std::string& text) {
  fs::create_directories(f.parent_path());
  testing::WriteFile(f, text);
}

// Edits a text file: replaces the first `from` with `to` (the test fails if absent).
void Replace(const fs::path& f, const std::string& from, const std::string& to) {
  std::string s = testing::ReadFile(f);
  const auto at = s.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << f;
  s.replace(at, from.size(), to);
  testing::WriteFile(f, s);
}

std::string HugePng() {
  const unsigned char png[] = {0x89, 'P',  'N', 'G', '\r', '\n', 0x1a, '\n', 0,    0,    0,
                               13,   'I',  'H', 'D', 'R',  0x00, 0x01, 0x86, 0xa0, 0x00, 0x01,
                               0x86, 0xa0, 8,   0,   0,    0,    0,    0,    0,    0,    0};
  return std::string(reinterpret_cast<const char*>(png), sizeof png);
}

const char* kPcdHeader = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

fs::path Frame(const fs::path& rec, int frame, const std::string& cam) {
  return rec / "frames" / fmt::format("{:06d}", frame) / (cam + ".png");
}

std::vector<Case> Cases() {
  const auto process = [](const fs::path& rec, const fs::path&) {
    return Args{"process", rec.string()};
  };
  // --force on the frame a case damages (the others' results must not change at all).
  const auto process_force_frame = [](int frame) {
    return [frame](const fs::path& rec, const fs::path&) {
      return Args{"process", rec.string(), "--force", "--frames", std::to_string(frame)};
    };
  };
  const auto process_force = process_force_frame(0);
  const auto info = [](const fs::path& rec, const fs::path&) { return Args{"info", rec.string()}; };
  const auto export_csv = [](const fs::path& rec, const fs::path& tmp) {
    return Args{"export", rec.string(), "--csv", (tmp / "out.csv").string()};
  };
  const auto calibrate = [](const fs::path& rec, const fs::path&) {
    return Args{"calibrate", rec.string()};
  };
  const auto none = [](const fs::path&, const fs::path&) {};
  const auto scan = [](const std::string& file) {
    return [file](const fs::path&, const fs::path& tmp) {
      return Args{"register",         "--scan", (tmp / file).string(), "--design",
                  "cylinder:203,650", "--out",  (tmp / "out").string()};
    };
  };
  const auto rig = [](const std::string& from, const std::string& to) {
    return
        [from, to](const fs::path& rec, const fs::path&) { Replace(rec / "rig.yaml", from, to); };
  };
  const auto cal = [](const std::string& from, const std::string& to) {
    return [from, to](const fs::path& rec, const fs::path&) {
      Replace(rec / "results" / "calibration.yaml", from, to);
    };
  };
  std::vector<Case> c;
  // rig.yaml
  c.push_back({"RigMissing",
               [](const fs::path& rec, const fs::path&) { fs::remove(rec / "rig.yaml"); }, info, 1,
               "rig.yaml"});
  c.push_back({"RigNotYaml",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "rig.yaml", "{{{ this is not yaml");
               },
               process, 1, "rig.yaml"});
  c.push_back({"RigUnknownSide", rig("side:right", "side:middle"), process, 1, "side"});
  c.push_back({"RigRoiInsideOut",
               rig("max:[ 4.2150000000000000e+02", "max:[ -4.2150000000000000e+02"), process, 1,
               "roi_world"});
  c.push_back({"RigBoardWithoutCorners", rig("cols: 9", "cols: 0"), info, 1, "board"});
  c.push_back({"RigPairWithOneCamera", rig("pair:B, side:right", "pair:C, side:right"), process, 1,
               "pair"});
  c.push_back({"RigSectionAboveTheSpecimen",
               rig("sections_mm: [ 150., 450. ]", "sections_mm: [ 150., 1450. ]"), process, 1,
               "sections_mm"});
  // frames/index.csv
  c.push_back(
      {"IndexWithoutHeader",
       [](const fs::path& rec, const fs::path&) { Write(rec / "frames" / "index.csv", ""); },
       process, 1, "index.csv"});
  c.push_back({"IndexFrameNotANumber",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "frames" / "index.csv", "frame,timestamp_s\n0,0\nx,60\n2,120\n");
               },
               process, 1, "index.csv:3"});
  c.push_back({"IndexDuplicateFrame",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "frames" / "index.csv", "frame,timestamp_s\n0,0\n1,60\n1,61\n");
               },
               process, 1, "index.csv:4"});
  c.push_back({"IndexNegativeFrame",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "frames" / "index.csv", "frame,timestamp_s\n-1,0\n");
               },
               process, 1, "index.csv:2"});
  c.push_back({"IndexTimestampNotANumber",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "frames" / "index.csv", "frame,timestamp_s\n0,soon\n");
               },
               info, 1, "index.csv:2"});
  // frame images: --force must keep the frame's good result when the new attempt fails
  c.push_back(
      {"FrameImageNotAPng",
       [](const fs::path& rec, const fs::path&) { Write(Frame(rec, 1, "cam2"), "not a png"); },
       process_force_frame(1), 3, "camera cam2: cannot read frames/000001/cam2.png",
       Where::kStdout});
  c.push_back(
      {"FrameImageHugeHeader",
       [](const fs::path& rec, const fs::path&) { Write(Frame(rec, 2, "cam0"), HugePng()); },
       process_force_frame(2), 3, "states 100000 x 100000 pixels", Where::kStdout});
  c.push_back({"FrameImageWrongSize",
               [](const fs::path& rec, const fs::path&) {
                 const cv::Mat img =
                     cv::imread(Frame(rec, 0, "cam1").string(), cv::IMREAD_UNCHANGED);
                 cv::Mat small;
                 cv::resize(img, small, {img.cols / 2, img.rows / 2});
                 cv::imwrite(Frame(rec, 0, "cam1").string(), small);
               },
               process_force, 3,
               "camera cam1 (pair A): image is 800 x 600 px, the calibration expects 1600 x 1200",
               Where::kStdout});
  c.push_back({"FrameImageMissing",
               [](const fs::path& rec, const fs::path&) { fs::remove(Frame(rec, 1, "cam3")); },
               process_force_frame(1), 3, "missing image(s): frames/000001/cam3.png",
               Where::kStdout});
  c.push_back({"FrameImageEmptyFile",
               [](const fs::path& rec, const fs::path&) { Write(Frame(rec, 0, "cam0"), ""); },
               process_force, 3, "frames/000000/cam0.png", Where::kStdout});
  // reference/laser.csv
  c.push_back({"LaserNotANumber",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "reference" / "laser.csv",
                       "timestamp_s,height_mm,diameter_mm\n0,150,203.3\n60,150,wide\n");
               },
               export_csv, 1, "laser.csv:3"});
  c.push_back({"LaserMissingColumn",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "reference" / "laser.csv", "timestamp_s,height_mm\n0,150\n");
               },
               process, 1, "laser.csv"});
  // results/calibration.yaml
  c.push_back({"CalibrationAbsurdImageSize",
               cal("image_size: [ 1600, 1200 ]", "image_size: [ -5, 1000000000 ]"), process_force,
               1, "image_size"});
  c.push_back({"CalibrationNanInK",
               cal("K: !!opencv-matrix\n         rows: 3\n         cols: 3\n         dt: d\n       "
                   "  data: [ ",
                   "K: !!opencv-matrix\n         rows: 3\n         cols: 3\n         dt: d\n       "
                   "  data: [ .nan, "),
               process_force, 1, "cameras[0].K"});
  c.push_back({"CalibrationUnknownCamera", cal("left: cam2", "left: cam7"), process_force, 1,
               "names camera 'cam7'"});
  c.push_back({"CalibrationNotYaml",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "results" / "calibration.yaml", "\x01\x02 not yaml {{{");
               },
               process_force, 1, "calibration.yaml"});
  c.push_back({"CalibrationWrongShape",
               cal("rows: 3\n         cols: 3", "rows: 1\n         cols: 9"), process_force, 1,
               "expected a 3x3 matrix, found 1x9"});
  c.push_back({"CalibrationMissing",
               [](const fs::path& rec, const fs::path&) {
                 fs::remove(rec / "results" / "calibration.yaml");
               },
               process_force, 1, "no calibration; run `tubescope calibrate"});
  // options
  c.push_back({"UnknownReferencePair", none,
               [](const fs::path& rec, const fs::path&) {
                 return Args{"process", rec.string(), "--force", "--reference-pair", "C"};
               },
               2, "option pipeline.reference_pair = 'C'"});
  c.push_back({"FrameRangeBackwards", none,
               [](const fs::path& rec, const fs::path&) {
                 return Args{"process", rec.string(), "--force", "--frames", "2:1"};
               },
               1, "--frames '2:1'"});
  c.push_back({"NegativeJobs", none,
               [](const fs::path& rec, const fs::path&) {
                 return Args{"process", rec.string(), "--jobs", "-3"};
               },
               2, "--jobs"});
  c.push_back({"UnknownOption", none,
               [](const fs::path& rec, const fs::path&) {
                 return Args{"process", rec.string(), "--frobnicate"};
               },
               2, "--frobnicate"});
  // results/tubescope.db
  c.push_back({"DatabaseGarbage",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "results" / "tubescope.db", std::string(8192, 'x'));
                 fs::remove(rec / "results" / "tubescope.db-wal");
                 fs::remove(rec / "results" / "tubescope.db-shm");
               },
               process, 1, "tubescope.db", Where::kStderr, false, true});
  c.push_back({"DatabaseGarbageExport",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "results" / "tubescope.db", std::string(8192, 'x'));
                 fs::remove(rec / "results" / "tubescope.db-wal");
                 fs::remove(rec / "results" / "tubescope.db-shm");
               },
               export_csv, 1, "tubescope.db", Where::kStderr, false, true});
  c.push_back(
      {"ExportIntoAFolderThatIsAFile",
       [](const fs::path&, const fs::path& tmp) { Write(tmp / "notes.txt", "x"); },
       [](const fs::path& rec, const fs::path& tmp) {
         return Args{"export", rec.string(), "--csv", (tmp / "notes.txt" / "d.csv").string()};
       },
       1, "notes.txt"});
  c.push_back({"ReportWithoutDatabase",
               [](const fs::path& rec, const fs::path&) {
                 fs::rename(rec / "results", rec / "results.moved");
               },
               [](const fs::path& rec, const fs::path&) {
                 return Args{"report", rec.string()};
               },
               1, "tubescope process", Where::kStderr, false, true});
  c.push_back({"InfoNotARecord", none,
               [](const fs::path&, const fs::path& tmp) {
                 return Args{"info", tmp.string()};
               },
               1, "rig.yaml"});
  // calibrate
  c.push_back({"CalibrateStereoViewNotAPng",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "calibration" / "stereo" / "A" / "003_cam1.png", "garbage");
               },
               calibrate, 1, "calibration/stereo/A/003_cam1.png", Where::kStderr, true});
  c.push_back({"CalibrateWorldImageHugeHeader",
               [](const fs::path& rec, const fs::path&) {
                 Write(rec / "calibration" / "world" / "cam2.png", HugePng());
               },
               calibrate, 1, "calibration/world/cam2.png", Where::kStderr, true});
  c.push_back({"CalibrateViewsWithoutBoard",
               [](const fs::path& rec, const fs::path&) {
                 for (const auto& e :
                      fs::directory_iterator(rec / "calibration" / "stereo" / "B")) {
                   const cv::Mat img = cv::imread(e.path().string(), cv::IMREAD_GRAYSCALE);
                   cv::imwrite(e.path().string(), cv::Mat(img.size(), CV_8U, cv::Scalar(128)));
                 }
               },
               calibrate, 1, "no chessboard found in", Where::kStderr, true});
  c.push_back({"CalibrateViewOfAnotherSize",
               [](const fs::path& rec, const fs::path&) {
                 const fs::path f = rec / "calibration" / "stereo" / "A" / "002_cam0.png";
                 const cv::Mat img = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
                 cv::Mat big;
                 cv::resize(img, big, {img.cols * 2, img.rows * 2});
                 cv::imwrite(f.string(), big);
               },
               calibrate, 1, "002_cam0.png", Where::kStderr, true});
  // register / register-views: cloud and design files
  c.push_back({"RegisterEmptyPcd",
               [](const fs::path&, const fs::path& tmp) { Write(tmp / "scan.pcd", ""); },
               scan("scan.pcd"), 1, "scan.pcd"});
  c.push_back({"RegisterPcdHeaderLies",
               [](const fs::path&, const fs::path& tmp) {
                 Write(tmp / "scan.pcd",
                       std::string(kPcdHeader) +
                           "WIDTH 500000\nHEIGHT 1\nPOINTS 500000\nDATA binary\nxyz");
               },
               scan("scan.pcd"), 1, "needs 6000000 bytes"});
  c.push_back({"RegisterPlyClaimsTwoBillionVertices",
               [](const fs::path&, const fs::path& tmp) {
                 Write(tmp / "scan.ply",
                       "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\n"
                       "property float x\nproperty float y\nproperty float z\nend_header\n");
               },
               scan("scan.ply"), 1, "scan.ply"});
  c.push_back({"RegisterScanMissing", none, scan("nothing.pcd"), 2, "nothing.pcd"});
  c.push_back({"RegisterPlyWithoutVertices",
               [](const fs::path&, const fs::path& tmp) {
                 Write(tmp / "scan.ply",
                       "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                       "property float y\nproperty float z\nend_header\n");
               },
               scan("scan.ply"), 1, "scan.ply: the scan has 0 points (an empty cloud)"});
  c.push_back({"RegisterPcfWithoutComponents",
               [](const fs::path&, const fs::path& tmp) {
                 std::string t = "UNITS-BORE MM\nUNITS-CO-ORDS MM\n";
                 for (int i = 0; i < 200; ++i) t += "GIZMO\n    END-POINT 0 0 0 10\n";
                 Write(tmp / "line.pcf", t);
                 Write(tmp / "scan.pcd", std::string(kPcdHeader) +
                                             "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 0\n");
               },
               [](const fs::path&, const fs::path& tmp) {
                 return Args{"register",
                             "--scan",
                             (tmp / "scan.pcd").string(),
                             "--design",
                             (tmp / "line.pcf").string(),
                             "--out",
                             (tmp / "out").string()};
               },
               1, "no piping component"});
  c.push_back({"RegisterPcfBadNumber",
               [](const fs::path&, const fs::path& tmp) {
                 Write(tmp / "line.pcf",
                       "PIPE\n    END-POINT 0 0 0 100\n    END-POINT 1 zero 0 100\n");
                 Write(tmp / "scan.pcd", std::string(kPcdHeader) +
                                             "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 0\n");
               },
               [](const fs::path&, const fs::path& tmp) {
                 return Args{"register",
                             "--scan",
                             (tmp / "scan.pcd").string(),
                             "--design",
                             (tmp / "line.pcf").string(),
                             "--out",
                             (tmp / "out").string()};
               },
               1, "line.pcf:3"});
  c.push_back({"RegisterInitWrongCount",
               [](const fs::path&, const fs::path& tmp) {
                 Write(tmp / "scan.pcd", std::string(kPcdHeader) +
                                             "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 0\n");
               },
               [](const fs::path&, const fs::path& tmp) {
                 return Args{"register",
                             "--scan",
                             (tmp / "scan.pcd").string(),
                             "--design",
                             "cylinder:203,650",
                             "--init",
                             "1,2",
                             "--out",
                             (tmp / "out").string()};
               },
               1, "--init"});
  c.push_back({"RegisterViewsEmptyPcd",
               [](const fs::path&, const fs::path& tmp) {
                 Write(tmp / "a.pcd", "");
                 Write(tmp / "b.pcd", "");
               },
               [](const fs::path&, const fs::path& tmp) {
                 return Args{"register-views",         "--view", (tmp / "a.pcd").string(), "--view",
                             (tmp / "b.pcd").string(), "--out",  (tmp / "model").string()};
               },
               1, "a.pcd"});
  // simulate / acquire
  c.push_back({"SimulateUnknownPreset", none,
               [](const fs::path&, const fs::path& tmp) {
                 return Args{"simulate", "--out", (tmp / "sim").string(), "--preset", "nosuch"};
               },
               1, "unknown simulator preset 'nosuch'"});
  c.push_back({"SimulateOntoAnExistingRecord", none,
               [](const fs::path& rec, const fs::path&) {
                 return Args{"simulate", "--out", rec.string(), "--preset", "demo"};
               },
               1, "already exists and is not empty"});
  c.push_back(
      {"AcquireRigMissing", none,
       [](const fs::path&, const fs::path& tmp) {
         return Args{
             "acquire", "--rig", (tmp / "rig.yaml").string(), "--out", (tmp / "rec").string(),
             "--count", "1"};
       },
       2, "rig.yaml"});
  c.push_back(
      {"AcquireRigInvalid",
       [](const fs::path&, const fs::path& tmp) {
         Write(tmp / "rig.yaml", "%YAML:1.0\n---\ncameras: 7\n");
       },
       [](const fs::path&, const fs::path& tmp) {
         return Args{
             "acquire", "--rig", (tmp / "rig.yaml").string(), "--out", (tmp / "rec").string(),
             "--count", "1"};
       },
       1, "rig.yaml"});
  return c;
}

// The records every case starts from: a processed 3-frame record (pair B moved from frame 1,
// the simulator's exact calibration), and a small one with calibration views.
class BadInput : public ::testing::TestWithParam<Case> {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    const fs::path source = testing::ThreeFrameRecord();
    // Processed once per build of the binary and shared by the cases' processes.
    const std::string key = Hex64(Fnv1a64(source.parent_path().filename().string(),
                                          std::stoull(FileChecksum(TUBESCOPE_BIN), nullptr, 16)));
    processed_ = testing::CachedFolder(
                     "bad-input-processed", key,
                     [&](const fs::path& dir) {
                       const fs::path rec = dir / "rec";
                       testing::CopyTree(source, rec);
                       fs::create_directories(rec / "results");
                       fs::copy_file(source.parent_path() / "rec.truth" / "calibration.yaml",
                                     rec / "results" / "calibration.yaml");
                       const auto r = testing::RunTubescope({"process", rec.string()});
                       if (r.exit_code != 0) throw Error("processing failed: " + r.out + r.err);
                     }) /
                 "rec";
    sim::SimConfig k = sim::Preset("default");
    k.frames = 1;
    k.views_per_pair = 7;
    sim::ScaleImages(&k, 0.5);
    calibration_ = testing::CachedSimRecord("bad-input-calibration", k);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static testing::TempDir* dir_;
  static fs::path processed_, calibration_;
};
testing::TempDir* BadInput::dir_ = nullptr;
fs::path BadInput::processed_, BadInput::calibration_;

// What must survive a refused command: every measurement and every mesh file.
std::string Results(const fs::path& rec) {
  std::string out;
  if (!fs::exists(rec / "results" / "tubescope.db")) return "no database";
  auto db = Database::Open(rec / "results" / "tubescope.db");
  for (const Measurement& m : ResultStore(*db).Measurements()) {
    out += fmt::format("{} {} {} {} {:.17g}\n", m.frame, m.height_mm, ToString(m.method),
                       ToString(m.estimator), m.diameter_mm);
  }
  for (const auto& [file, sum] : testing::ChecksumTree(rec / "results" / "meshes")) {
    out += file + " " + sum + "\n";
  }
  return out;
}

TEST_P(BadInput, IsRefusedOnOneLineNamingTheCulpritAndLosesNothing) {
  const Case& c = GetParam();
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  testing::CopyTree(c.calibration_record ? calibration_ : processed_, rec);
  const std::string results_before = c.calibration_record ? "" : Results(rec);
  c.setup(rec, tmp.path());
  const auto inputs = testing::ChecksumTree(rec, "results");
  const auto damaged_results =
      c.results_replaced ? testing::ChecksumTree(rec) : std::map<std::string, std::string>{};

  const testing::CommandResult r = testing::RunTubescope(c.args(rec, tmp.path()));
  EXPECT_EQ(r.exit_code, c.exit_code) << r.out << r.err;
  // One error line (stderr), or the FAILED line of the frame (stdout, exit 3).
  const std::string& text = c.where == Where::kStderr ? r.err : r.out;
  const std::string marker = c.where == Where::kStderr ? "tubescope: " : "FAILED frame";
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.find(marker) != std::string::npos &&
        (c.where == Where::kStdout || line.find("error:") != std::string::npos)) {
      lines.push_back(line);
    }
  }
  ASSERT_EQ(lines.size(), 1u) << "expected one error line:\n" << r.err << r.out;
  EXPECT_NE(lines[0].find(c.message), std::string::npos) << lines[0];
  // Nothing of the record changed, and every earlier result is still there.
  EXPECT_EQ(testing::ChecksumTree(rec, "results"), inputs) << "the inputs were modified";
  if (c.results_replaced) {
    EXPECT_EQ(testing::ChecksumTree(rec, ""), damaged_results)
        << "the damaged results were touched";
  } else if (!c.calibration_record) {
    EXPECT_EQ(Results(rec), results_before) << "an earlier result was lost";
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::ValuesIn(Cases()),
                         [](const auto& p) { return p.param.name; });

TEST(BadInputSuite, CoversEveryFileOfARecordAndEveryCommand) {
  const std::vector<Case> cases = Cases();
  EXPECT_GE(cases.size(), 40u);
  std::map<std::string, int> commands;
  for (const Case& c : cases) {
    testing::TempDir tmp;
    ++commands[c.args(tmp.path() / "rec", tmp.path()).at(0)];
  }
  for (const char* cmd : {"info", "process", "export", "report", "calibrate", "register",
                          "register-views", "simulate", "acquire"}) {
    EXPECT_GT(commands[cmd], 0) << cmd;
  }
}

}  // namespace
}  // namespace tubescope
