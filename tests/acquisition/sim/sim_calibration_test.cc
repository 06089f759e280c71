// Quality bars of the simulated rig, checked with plain OpenCV: rendered board corners lie
// where cv::projectPoints puts them, and calibrating from the rendered views recovers the
// true focal length and baseline.
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "acquisition/sim/render.h"
#include "acquisition/sim/sim_rig.h"

namespace tubescope::sim {
namespace {

struct PairViews {
  std::vector<Target> targets;
  std::vector<cv::Mat> left, right;
};

// Renders every stereo view of pair A of a preset once per test binary.
const PairViews& Views(const std::string& preset) {
  static std::map<std::string, PairViews> cache;
  auto it = cache.find(preset);
  if (it != cache.end()) return it->second;
  static std::map<std::string, SimRig> rigs;
  const SimRig& rig = rigs.emplace(preset, Preset(preset)).first->second;
  PairViews v;
  v.targets = rig.StereoTargets(0);
  const RayGrid grid_l(rig.cameras()[0].intrinsics, 2), grid_r(rig.cameras()[1].intrinsics, 2);
  for (std::size_t i = 0; i < v.targets.size(); ++i) {
    const Scene scene = rig.CalibrationScene(v.targets[i]);
    RenderOptions o;
    o.noise_key = 100 + i;
    v.left.push_back(Render(scene, rig.cameras()[0], grid_l, o));
    o.noise_key = 200 + i;
    v.right.push_back(Render(scene, rig.cameras()[1], grid_r, o));
  }
  return cache.emplace(preset, std::move(v)).first->second;
}

const SimRig& TheRig(const std::string& preset) {
  static std::map<std::string, SimRig> rigs;
  return rigs.emplace(preset, Preset(preset)).first->second;
}

std::vector<cv::Point2f> Truth(const SimCamera& cam, const Target& t) {
  std::vector<cv::Point2f> out;
  for (const Eigen::Vector3d& p : t.ObjectPoints()) {
    const Eigen::Vector2d px = cam.ProjectWorld(t.T_world_board * p);
    out.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
  }
  return out;
}

bool Detect(const cv::Mat& img, const Board& b, std::vector<cv::Point2f>* corners) {
  const cv::Size size(b.cols, b.rows);
  if (b.type == BoardType::kChessboard) {
    if (!cv::findChessboardCorners(img, size, *corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      return false;
    }
    cv::cornerSubPix(img, *corners, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 60, 1e-4));
    return true;
  }
  // Oblique views over a dotted backdrop need the clustering grid finder.
  return cv::findCirclesGrid(img, size, *corners, cv::CALIB_CB_ASYMMETRIC_GRID) ||
         cv::findCirclesGrid(img, size, *corners,
                             cv::CALIB_CB_ASYMMETRIC_GRID | cv::CALIB_CB_CLUSTERING);
}

TEST(SimCalibration, ChessboardCornersAreWhereProjectPointsPutsThem) {
  const PairViews& v = Views("default");
  const SimRig& rig = TheRig("default");
  double sum2 = 0.;
  int n = 0, detected = 0;
  for (std::size_t i = 0; i < v.targets.size(); ++i) {
    for (int side = 0; side < 2; ++side) {
      std::vector<cv::Point2f> corners;
      const cv::Mat& img = side == 0 ? v.left[i] : v.right[i];
      if (!Detect(img, rig.config().board, &corners)) continue;
      ++detected;
      const auto truth = Truth(rig.cameras()[side], v.targets[i]);
      ASSERT_EQ(corners.size(), truth.size());
      // findChessboardCorners may number from the opposite corner: compare either order.
      double fwd = 0., rev = 0.;
      for (std::size_t k = 0; k < truth.size(); ++k) {
        fwd += std::pow(cv::norm(corners[k] - truth[k]), 2);
        rev += std::pow(cv::norm(corners[truth.size() - 1 - k] - truth[k]), 2);
      }
      sum2 += std::min(fwd, rev);
      n += static_cast<int>(truth.size());
    }
  }
  EXPECT_GE(detected, static_cast<int>(2 * v.targets.size()) - 2) << "boards not found";
  const double rms = std::sqrt(sum2 / n);
  RecordProperty("corner_rms_px", std::to_string(rms));
  EXPECT_LT(rms, 0.1) << "px RMS over " << n << " corners";
}

TEST(SimCalibration, OpenCVRecoversFocalLengthAndBaseline) {
  const PairViews& v = Views("default");
  const SimRig& rig = TheRig("default");
  const Board& b = rig.config().board;
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> left, right;
  Target probe;
  probe.board = b;
  std::vector<cv::Point3f> obj;
  for (const Eigen::Vector3d& p : probe.ObjectPoints()) {
    obj.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.f);
  }
  for (std::size_t i = 0; i < v.targets.size(); ++i) {
    std::vector<cv::Point2f> l, r;
    if (!Detect(v.left[i], b, &l) || !Detect(v.right[i], b, &r)) continue;
    // Put both in the truth's order (the detector may start at the opposite corner).
    for (auto* c : {&l, &r}) {
      const auto truth = Truth(rig.cameras()[c == &l ? 0 : 1], v.targets[i]);
      if (cv::norm((*c)[0] - truth[0]) > cv::norm((*c)[0] - truth.back())) {
        std::reverse(c->begin(), c->end());
      }
    }
    object.push_back(obj);
    left.push_back(l);
    right.push_back(r);
  }
  ASSERT_GE(object.size(), 10u);
  const cv::Size size(rig.cameras()[0].intrinsics.width, rig.cameras()[0].intrinsics.height);
  cv::Mat K1, D1, K2, D2, R, T, E, F;
  std::vector<cv::Mat> rv, tv;
  const double rms1 = cv::calibrateCamera(object, left, size, K1, D1, rv, tv);
  const double rms2 = cv::calibrateCamera(object, right, size, K2, D2, rv, tv);
  const double rms = cv::stereoCalibrate(object, left, right, K1, D1, K2, D2, size, R, T, E, F,
                                         cv::CALIB_FIX_INTRINSIC);
  for (int side = 0; side < 2; ++side) {
    const Intrinsics& in = rig.cameras()[side].intrinsics;
    const cv::Mat& K = side == 0 ? K1 : K2;
    EXPECT_NEAR(K.at<double>(0, 0) / in.fx, 1., 0.003) << "fx of cam" << side;
    EXPECT_NEAR(K.at<double>(1, 1) / in.fy, 1., 0.003) << "fy of cam" << side;
  }
  const Eigen::Isometry3d T_rl =
      rig.cameras()[1].T_world_cam.inverse() * rig.cameras()[0].T_world_cam;
  const double true_baseline = T_rl.translation().norm();
  EXPECT_NEAR(cv::norm(T), true_baseline, 0.5) << "mm";
  RecordProperty("rms_left", std::to_string(rms1));
  RecordProperty("rms_right", std::to_string(rms2));
  RecordProperty("rms_stereo", std::to_string(rms));
  EXPECT_LT(rms, 0.3);
}

}  // namespace
}  // namespace tubescope::sim

namespace tubescope::sim {
namespace {

// RMS distance between detected points and projected truth (either numbering direction).
double PointRms(const std::vector<cv::Point2f>& found, const std::vector<cv::Point2f>& truth) {
  double fwd = 0., rev = 0.;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    fwd += std::pow(cv::norm(found[k] - truth[k]), 2);
    rev += std::pow(cv::norm(found[truth.size() - 1 - k] - truth[k]), 2);
  }
  return std::sqrt(std::min(fwd, rev) / truth.size());
}

TEST(SimCalibration, CircleGridCentresAreDetected) {
  const PairViews& v = Views("circles-board");
  const SimRig& rig = TheRig("circles-board");
  int detected = 0;
  double sum2 = 0.;
  int n = 0;
  for (std::size_t i = 0; i < v.targets.size(); ++i) {
    std::vector<cv::Point2f> centres;
    if (!Detect(v.left[i], rig.config().board, &centres)) continue;
    ++detected;
    const double rms = PointRms(centres, Truth(rig.cameras()[0], v.targets[i]));
    sum2 += rms * rms * centres.size();
    n += static_cast<int>(centres.size());
  }
  EXPECT_GE(detected, static_cast<int>(v.targets.size()) - 1);
  // Blob centres of projected circles carry a small perspective bias (physics, not a bug).
  const double rms = std::sqrt(sum2 / std::max(n, 1));
  RecordProperty("circle_centre_rms_px", std::to_string(rms));
  EXPECT_LT(rms, 0.15) << "px";
}

TEST(SimCalibration, WorldBoardIsSeenByEveryCamera) {
  for (const std::string preset : {"default", "circles-board"}) {
    const SimRig& rig = TheRig(preset);
    const Scene scene = rig.CalibrationScene(rig.WorldTarget());
    for (std::size_t c = 0; c < rig.cameras().size(); ++c) {
      const SimCamera& cam = rig.cameras()[c];
      const RayGrid grid(cam.intrinsics, 2);
      const cv::Mat img = Render(scene, cam, grid, RenderOptions{});
      std::vector<cv::Point2f> pts;
      ASSERT_TRUE(Detect(img, rig.config().world_board, &pts)) << preset << " " << cam.id;
      const auto truth = Truth(cam, rig.WorldTarget());
      EXPECT_LT(PointRms(pts, truth), 0.15) << preset << " " << cam.id;
    }
  }
}

}  // namespace
}  // namespace tubescope::sim
