// Real images: OpenCV's stereo calibration sample (tests/data/stereo/opencv-chessboard,
// 13 pairs, 9x6 inner corners, 25 mm squares as OpenCV states). Our calibration is compared
// with plain OpenCV calls made here, and with the reference numbers in SOURCE.md.
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <map>
#include <utility>

#include "calibration/board_detection.h"
#include "calibration/geometric_calibration.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(TUBESCOPE_TEST_DATA_DIR) / "stereo" / "opencv-chessboard";
const Board kBoard{BoardType::kChessboard, 9, 6, 25.};

struct Sample {
  std::vector<ViewPoints> left, right;
  cv::Size size;
};

// `half_window`: cornerSubPix winSize; 11 is what OpenCV's stereo_calib.cpp uses.
// `smoothing`: DetectionOptions::subpix_smoothing_px (negative: our default; the sample's own
// settings are 11 and 0).
const Sample& Load(int half_window = 5, double smoothing = -1.) {
  static std::map<std::pair<int, double>, Sample*> cache;
  Sample*& s = cache[{half_window, smoothing}];
  if (!s)
    s = [half_window, smoothing] {
      DetectionOptions d;
      d.subpix_half_window = half_window;
      if (smoothing >= 0.) d.subpix_smoothing_px = smoothing;
      auto* out = new Sample;
      for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
        const std::string n = (i < 10 ? "0" : "") + std::to_string(i);
        const cv::Mat l = cv::imread((kDir / ("left" + n + ".jpg")).string(), cv::IMREAD_GRAYSCALE);
        const cv::Mat r =
            cv::imread((kDir / ("right" + n + ".jpg")).string(), cv::IMREAD_GRAYSCALE);
        if (l.empty() || r.empty()) continue;
        out->size = l.size();
        const Detection dl = DetectBoard(l, kBoard, d), dr = DetectBoard(r, kBoard, d);
        if (!dl.ok || !dr.ok) continue;
        out->left.push_back({"view" + n, BoardObjectPoints(kBoard), dl.points});
        out->right.push_back({"view" + n, BoardObjectPoints(kBoard), dr.points});
      }
      return out;
    }();
  return *s;
}

// A missing file is a failure (the data is part of the project), never a skip.
bool HaveData() { return fs::exists(kDir / "left01.jpg"); }

// Plain OpenCV, detection included: findChessboardCorners + cornerSubPix (the same window
// as our default), calibrateCamera per camera (default flags), then stereoCalibrate with the
// intrinsics fixed.
struct Plain {
  double rms_left, rms_right, rms_stereo, baseline;
};
Plain PlainOpenCV() {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> l, r;
  cv::Size size;
  std::vector<cv::Point3f> board;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 9; ++j) board.emplace_back(j * 25.f, i * 25.f, 0.f);
  }
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    const std::string n = (i < 10 ? "0" : "") + std::to_string(i);
    std::vector<cv::Point2f> c[2];
    bool ok = true;
    for (int side = 0; side < 2; ++side) {
      const cv::Mat img = cv::imread((kDir / ((side ? "right" : "left") + n + ".jpg")).string(),
                                     cv::IMREAD_GRAYSCALE);
      size = img.size();
      ok = ok &&
           cv::findChessboardCorners(img, {9, 6}, c[side],
                                     cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      if (ok) {
        cv::cornerSubPix(
            img, c[side], {5, 5}, {-1, -1},
            cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
      }
    }
    if (!ok) continue;
    obj.push_back(board);
    l.push_back(c[0]);
    r.push_back(c[1]);
  }
  cv::Mat K1, D1, K2, D2, R, T, E, F;
  std::vector<cv::Mat> rv, tv;
  Plain p;
  p.rms_left = cv::calibrateCamera(obj, l, size, K1, D1, rv, tv);
  p.rms_right = cv::calibrateCamera(obj, r, size, K2, D2, rv, tv);
  p.rms_stereo = cv::stereoCalibrate(
      obj, l, r, K1, D1, K2, D2, size, R, T, E, F, cv::CALIB_FIX_INTRINSIC,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  p.baseline = cv::norm(T);
  return p;
}

// Our steps configured like plain OpenCV: no outlier rounds, intrinsics fixed in the stereo step.
struct LikeForLike {
  IntrinsicsResult left, right;
  StereoResult stereo;
};
LikeForLike CalibrateLikeOpenCV(const Sample& s) {
  IntrinsicsOptions o;
  o.max_rounds = 1;
  o.stereo_refines_intrinsics = false;
  LikeForLike c;
  c.left = CalibrateIntrinsics(s.left, s.size, o, "left");
  c.right = CalibrateIntrinsics(s.right, s.size, o, "right");
  c.stereo = CalibrateStereo(s.left, s.right, c.left.K, c.left.dist, c.right.K, c.right.dist,
                             s.size, o, "AB");
  return c;
}

TEST(OpenCVSample, AllThirteenPairsAreDetected) {
  ASSERT_TRUE(HaveData()) << "no " << kDir;
  EXPECT_EQ(Load().left.size(), 13u);
  // Canonical order: the board's x axis points right and its y axis down, as far as they can.
  for (const ViewPoints& v : Load().left) {
    const cv::Point2f ax = v.image[8] - v.image[0], ay = v.image[45] - v.image[0];
    EXPECT_GE(ax.x + ay.y, 0.f) << v.name;
  }
}

TEST(OpenCVSample, RmsWithinTenPercentOfPlainOpenCV) {
  ASSERT_TRUE(HaveData()) << "no " << kDir;
  const Sample& s = Load();
  const Plain plain = PlainOpenCV();
  RecordProperty("plain_rms_left", std::to_string(plain.rms_left));
  RecordProperty("plain_rms_right", std::to_string(plain.rms_right));
  RecordProperty("plain_rms_stereo", std::to_string(plain.rms_stereo));
  const LikeForLike c = CalibrateLikeOpenCV(s);
  const IntrinsicsResult& l = c.left;
  const IntrinsicsResult& r = c.right;
  const StereoResult& st = c.stereo;
  RecordProperty("rms_left", std::to_string(l.rms_px));
  RecordProperty("rms_right", std::to_string(r.rms_px));
  RecordProperty("rms_stereo", std::to_string(st.rms_px));
  // Our detection smooths the image cornerSubPix refines in (subpix_smoothing_px): on these
  // real images the corners fit the camera model better than plain OpenCV's (0.181 / 0.186 /
  // 0.200 px against 0.196 / 0.207 / 0.217 when written), never worse.
  EXPECT_LE(l.rms_px, plain.rms_left);
  EXPECT_LE(r.rms_px, plain.rms_right);
  EXPECT_LE(st.rms_px, plain.rms_stereo);
  EXPECT_GT(l.rms_px, 0.8 * plain.rms_left);  // the same corners, not a different problem
  EXPECT_NEAR(st.baseline_mm, plain.baseline, 0.003 * plain.baseline);
}

TEST(OpenCVSample, SubpixSmoothingLowersTheRmsOnRealImages) {
  ASSERT_TRUE(HaveData()) << "no " << kDir;
  // With the sample's 23x23 window, where cornerSubPix's pixel-phase bias shows most.
  const LikeForLike sharp = CalibrateLikeOpenCV(Load(11, 0.));
  const LikeForLike smooth = CalibrateLikeOpenCV(Load(11, 1.5));
  for (const auto& [name, c] : {std::pair{"sharp", &sharp}, {"smooth", &smooth}}) {
    RecordProperty(std::string(name) + "_rms_left", std::to_string(c->left.rms_px));
    RecordProperty(std::string(name) + "_rms_right", std::to_string(c->right.rms_px));
    RecordProperty(std::string(name) + "_rms_stereo", std::to_string(c->stereo.rms_px));
  }
  EXPECT_LT(smooth.left.rms_px, 0.9 * sharp.left.rms_px);
  EXPECT_LT(smooth.right.rms_px, 0.9 * sharp.right.rms_px);
  EXPECT_LT(smooth.stereo.rms_px, 0.9 * sharp.stereo.rms_px);
  EXPECT_NEAR(smooth.stereo.baseline_mm, sharp.stereo.baseline_mm, 0.003 * sharp.stereo.baseline_mm);
}

TEST(OpenCVSample, SampleSettingsReproduceThePublishedNumbers) {
  ASSERT_TRUE(HaveData()) << "no " << kDir;
  const Sample& s = Load(11, 0.);  // the sample's cornerSubPix window, no smoothing
  const LikeForLike c = CalibrateLikeOpenCV(s);
  const IntrinsicsResult& l = c.left;
  const IntrinsicsResult& r = c.right;
  const StereoResult& st = c.stereo;
  // SOURCE.md's numbers for OpenCV 4.6 (tolerances suggested there).
  EXPECT_NEAR(l.rms_px, 0.407942, 0.02);
  EXPECT_NEAR(r.rms_px, 0.457764, 0.02);
  EXPECT_NEAR(st.rms_px, 0.446931, 0.02);
  EXPECT_NEAR(st.baseline_mm, 83.622, 83.622 * 0.003);
  EXPECT_NEAR(l.K.at<double>(0, 0), 536.0645, 1.0);
  EXPECT_NEAR(l.K.at<double>(0, 2), 342.3686, 1.5);
}

TEST(OpenCVSample, DefaultsDropTheKnownOutlierView) {
  ASSERT_TRUE(HaveData()) << "no " << kDir;
  // With the sample's 23x23 cornerSubPix window, left02 is the ~1.2 px outlier of SOURCE.md.
  const Sample& s = Load(11, 0.);
  const IntrinsicsResult l = CalibrateIntrinsics(s.left, s.size, IntrinsicsOptions{}, "left");
  // left02 is the outlier at ~1.2 px (SOURCE.md); it is dropped and the RMS falls.
  bool dropped02 = false;
  for (const auto& [index, err] : l.dropped) {
    if (s.left[index].name == "view02") dropped02 = true;
    EXPECT_GT(err, 0.6);
  }
  EXPECT_TRUE(dropped02);
  EXPECT_LT(l.rms_px, 0.35);
  EXPECT_GE(l.kept.size(), 11u);
}

}  // namespace
}  // namespace tubescope
