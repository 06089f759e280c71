#include "acquisition/live/calibration_capture.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <future>
#include <set>
#include <thread>

#include <fmt/core.h>

#include "calibration/board_detection.h"
#include "calibration/image_io.h"
#include "core/record/test_record.h"
#include "core/util/atomic_file.h"

namespace tubescope {
namespace fs = std::filesystem;
namespace {

constexpr int kGridCols = 8, kGridRows = 6;

struct Coverage {
  std::map<std::string, std::set<int>> cells;  // camera -> cells reached
  void Add(const std::string& camera, const std::vector<cv::Point2f>& points, cv::Size size) {
    for (const cv::Point2f& p : points) {
      const int cx = std::clamp(static_cast<int>(p.x * kGridCols / size.width), 0, kGridCols - 1);
      const int cy = std::clamp(static_cast<int>(p.y * kGridRows / size.height), 0, kGridRows - 1);
      cells[camera].insert(cy * kGridCols + cx);
    }
  }
  double Share(const std::string& camera) const {
    const auto it = cells.find(camera);
    return it == cells.end() ? 0.
                             : static_cast<double>(it->second.size()) / (kGridCols * kGridRows);
  }
};

}  // namespace

void CalibrationCaptureOptions::Check() const {
  options::Expect(!pair.empty(), "pair", pair, "a stereo pair id from rig.yaml, or world");
  options::ExpectNonNegative("count", count);
  options::ExpectNonNegative("interval_s", interval_s);
  options::ExpectInRange("enough_views", enough_views, 1, 10000);
  options::ExpectInRange("enough_coverage", enough_coverage, 0., 1.);
}

namespace {

// The cameras a capture triggers: the pair's two, or every camera for the world board; Error
// naming rig.yaml for a pair it does not have.
std::vector<Camera> CaptureCameras(const TestRecord& record, const std::string& pair_id) {
  const Rig& rig = record.rig();
  if (pair_id == "world") return rig.cameras;
  const StereoPair* pair = nullptr;
  for (const StereoPair& p : rig.pairs) {
    if (p.id == pair_id) pair = &p;
  }
  if (!pair) {
    std::string ids;
    for (const StereoPair& p : rig.pairs) ids += " " + p.id;
    throw Error(record.rig_path().string() + ": no stereo pair '" + pair_id + "' (pairs:" + ids +
                ", or world)");
  }
  return {rig.cameras[static_cast<std::size_t>(pair->left)],
          rig.cameras[static_cast<std::size_t>(pair->right)]};
}

// What the pair's views already on disk cover: their count, the next view's index, each
// camera's grid cells reached.
void ExistingViews(const TestRecord& record, const std::string& pair, const Board& board,
                   Coverage& coverage, int& views, int& next_index) {
  for (const StereoView& v : record.StereoViews(pair)) {
    next_index = std::max(next_index, v.index + 1);
    if (!v.missing.empty()) continue;
    ++views;
    for (const auto& [cam, file] : v.images) {
      const cv::Mat img = ReadImage(file, cv::IMREAD_GRAYSCALE);
      const Detection d = DetectBoard(img, board);
      if (d.ok) coverage.Add(cam, d.points, img.size());
    }
  }
}

// One buffer from every source (each triggered, collected in parallel with the rig's timeout).
std::vector<Grab> TriggerAll(std::vector<std::unique_ptr<CameraSource>>& sources,
                             double timeout_s) {
  for (auto& s : sources) s->Trigger();
  std::vector<std::future<Grab>> grabs;
  for (auto& s : sources) {
    grabs.push_back(std::async(std::launch::async,
                               [src = s.get(), timeout_s] { return src->Next(timeout_s); }));
  }
  std::vector<Grab> got;
  for (auto& g : grabs) got.push_back(g.get());
  return got;
}

// The board in every camera's buffer; the first camera without a buffer or the whole board
// makes the capture !ok with the reason.
std::vector<Detection> DetectInAll(const std::vector<Camera>& cams, const std::vector<Grab>& got,
                                   const Board& board, CaptureResult& report) {
  std::vector<Detection> found(cams.size());
  for (std::size_t i = 0; i < cams.size() && report.message.empty(); ++i) {
    if (got[i].status != GrabStatus::kOk) {
      report.message = fmt::format("camera {}: {}", cams[i].id, got[i].message);
      break;
    }
    cv::Mat gray = got[i].image;
    if (gray.type() != CV_8UC1) gray.convertTo(gray, CV_8U, 1. / 256.);
    found[i] = DetectBoard(gray, board);
    if (!found[i].ok) {
      report.message = fmt::format("camera {}: board not found ({})", cams[i].id, found[i].message);
    }
  }
  return found;
}

// The coverage so far and the advice: enough views (and, for a pair, coverage), else what to do.
void Advise(const std::vector<Camera>& cams, const Coverage& coverage, bool world,
            const CalibrationCaptureOptions& o, CaptureResult& report, bool& enough) {
  enough = report.views >= (world ? 1 : o.enough_views);
  std::string thin;
  for (const Camera& c : cams) {
    report.coverage[c.id] = coverage.Share(c.id);
    if (!world && report.coverage[c.id] < o.enough_coverage) {
      enough = false;
      thin += " " + c.id;
    }
  }
  report.advice =
      enough  ? "enough views"
      : world ? "capture the world board once, seen whole by every camera"
              : fmt::format(
                    "more views: {} of {}{}", report.views, o.enough_views,
                    thin.empty() ? "" : "; move the board towards the uncovered parts of" + thin);
}

// Waits for the next capture: the interval (in small steps, a stop request seen), or the user;
// false when the user finishes.
bool WaitForCapture(const CalibrationCaptureOptions& o, int k,
                    const std::function<bool()>& wait_for_user, StopFlag stop) {
  if (o.interval_s > 0. && k > 0) {
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<int>(o.interval_s * 1000));
    while (std::chrono::steady_clock::now() < until && !stop.Requested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
  }
  return !(o.interval_s <= 0. && wait_for_user && !wait_for_user());
}

}  // namespace

CalibrationCaptureSummary CaptureCalibrationViews(
    const fs::path& record_dir, const CameraFactory& factory, const CalibrationCaptureOptions& o,
    const std::function<void(const CaptureResult&)>& on_capture,
    const std::function<bool()>& wait_for_user, StopFlag stop) {
  o.Check();
  const TestRecord record = TestRecord::Open(record_dir);
  const Rig& rig = record.rig();
  const bool world = o.pair == "world";
  const std::vector<Camera> cams = CaptureCameras(record, o.pair);
  const Board& board = world ? rig.world_board : rig.board;
  Coverage coverage;
  int views = 0, next_index = 0;
  if (!world) ExistingViews(record, o.pair, board, coverage, views, next_index);
  std::vector<std::unique_ptr<CameraSource>> sources;
  for (const Camera& c : cams) {
    sources.push_back(factory(c));
    sources.back()->Start(rig.acquisition);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // see RecordShots
  CalibrationCaptureSummary summary;
  for (int k = 0; (o.count == 0 || k < o.count) && !stop.Requested(); ++k) {
    if (!WaitForCapture(o, k, wait_for_user, stop)) break;
    if (stop.Requested()) break;
    CaptureResult report;
    report.capture = k;
    ++summary.captures;
    const std::vector<Grab> got = TriggerAll(sources, rig.acquisition.timeout_s);
    const std::vector<Detection> found = DetectInAll(cams, got, board, report);
    if (report.message.empty()) {
      for (std::size_t i = 0; i < cams.size(); ++i) {
        const fs::path file = world ? record.world_dir() / (cams[i].id + ".png")
                                    : record.stereo_dir(o.pair) /
                                          fmt::format("{:03d}_{}.png", next_index, cams[i].id);
        fs::create_directories(file.parent_path());
        WriteAtomically(file, [&](const fs::path& tmp) {
          if (!cv::imwrite(tmp.string(), got[i].image))
            throw Error(file.string() + ": cannot write");
        });
        coverage.Add(cams[i].id, found[i].points, got[i].image.size());
      }
      report.ok = true;
      ++summary.kept;
      ++next_index;
      ++views;
    }
    report.views = world ? summary.kept : views;
    Advise(cams, coverage, world, o, report, summary.enough);
    summary.views = report.views;
    summary.coverage = report.coverage;
    if (on_capture) on_capture(report);
    if (world && report.ok) break;  // one world view
  }
  for (auto& s : sources) s->Stop();
  return summary;
}

}  // namespace tubescope
