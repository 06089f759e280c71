#include "calibration/geometric_calibration.h"

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <set>

#include "calibration/board_detection.h"
#include "calibration/calibration.h"
#include "calibration/rectification.h"
#include "core/util/error.h"
#include "core/util/log.h"

namespace tubescope {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Indices of views whose error is far above the rest.
std::vector<int> Outliers(const std::vector<double>& errors, const IntrinsicsOptions& o) {
  const double med = Median(errors);
  const double limit = std::max(o.outlier_factor * med, med + o.outlier_floor_px);
  std::vector<int> out;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (errors[i] > limit) out.push_back(static_cast<int>(i));
  }
  return out;
}

// One drop-and-redo round: removes the outlier views from `active` (recording them in
// `dropped`) and returns true, or returns false when the current set is final.
bool DropOutliers(const std::vector<double>& errors, int round, const IntrinsicsOptions& o,
                  std::vector<int>* active, std::vector<std::pair<int, double>>* dropped) {
  const std::vector<int> bad = Outliers(errors, o);
  if (bad.empty() || round + 1 >= o.max_rounds ||
      static_cast<int>(active->size() - bad.size()) < o.min_views) {
    return false;
  }
  std::vector<int> next;
  for (std::size_t k = 0; k < active->size(); ++k) {
    if (std::find(bad.begin(), bad.end(), static_cast<int>(k)) != bad.end()) {
      dropped->emplace_back((*active)[k], errors[k]);
    } else {
      next.push_back((*active)[k]);
    }
  }
  *active = next;
  return true;
}

}  // namespace

double CornerCoverage(const std::vector<ViewPoints>& views, cv::Size size, int cols, int rows) {
  std::set<int> cells;
  for (const ViewPoints& v : views) {
    for (const cv::Point2f& p : v.image) {
      const int cx = std::clamp(static_cast<int>(p.x * cols / size.width), 0, cols - 1);
      const int cy = std::clamp(static_cast<int>(p.y * rows / size.height), 0, rows - 1);
      cells.insert(cy * cols + cx);
    }
  }
  return static_cast<double>(cells.size()) / (cols * rows);
}

void IntrinsicsOptions::Check() const {
  options::ExpectNonNegative("flags", flags);
  options::Expect(outlier_factor >= 1. && std::isfinite(outlier_factor), "outlier_factor",
                  outlier_factor, "a number >= 1");
  options::ExpectNonNegative("outlier_floor_px", outlier_floor_px);
  options::ExpectInRange("max_rounds", max_rounds, 1, 100);
  options::ExpectInRange("min_views", min_views, 3, 10000);
  options::ExpectInRange("coverage_cols", coverage_cols, 1, 1000);
  options::ExpectInRange("coverage_rows", coverage_rows, 1, 1000);
}

IntrinsicsResult CalibrateIntrinsics(const std::vector<ViewPoints>& views, cv::Size size,
                                     const IntrinsicsOptions& o, const std::string& camera) {
  IntrinsicsResult r;
  std::vector<int> active(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) active[i] = static_cast<int>(i);
  for (int round = 0;; ++round) {
    if (static_cast<int>(active.size()) < o.min_views) {
      throw Error("camera " + camera + ": only " + std::to_string(active.size()) +
                  " usable board views, need at least " + std::to_string(o.min_views));
    }
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    for (int i : active) {
      obj.push_back(views[i].object);
      img.push_back(views[i].image);
    }
    std::vector<cv::Mat> rvecs, tvecs;
    cv::Mat std_intr, std_extr, per_view;
    r.K = cv::Mat();
    r.dist = cv::Mat();
    r.rms_px = cv::calibrateCamera(
        obj, img, size, r.K, r.dist, rvecs, tvecs, std_intr, std_extr, per_view, o.flags,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-9));
    std::vector<double> errors(per_view.begin<double>(), per_view.end<double>());
    r.kept = active;
    r.kept_error_px = errors;
    r.std_dev = std_intr.rowRange(0, 9).clone();
    if (!DropOutliers(errors, round, o, &active, &r.dropped)) break;
  }
  r.dist = r.dist.reshape(1, 1).colRange(0, 5).clone();
  std::vector<ViewPoints> used;
  for (int i : r.kept) used.push_back(views[i]);
  r.coverage = CornerCoverage(used, size, o.coverage_cols, o.coverage_rows);
  return r;
}

namespace {

// Epipolar error of the kept views: rectified corresponding corners should share their row.
void EpipolarErrors(const std::vector<ViewPoints>& left, const std::vector<ViewPoints>& right,
                    StereoResult& r) {
  double sum2 = 0.;
  std::size_t n = 0;
  for (int i : r.kept) {
    std::vector<cv::Point2f> lr, rr;
    cv::undistortPoints(left[i].image, lr, r.K1, r.D1, r.R1, r.P1);
    std::vector<cv::Point2f> ri = right[i].image;
    MatchPartnerOrder(left[i].image, &ri);
    cv::undistortPoints(ri, rr, r.K2, r.D2, r.R2, r.P2);
    for (std::size_t k = 0; k < lr.size(); ++k) {
      const double dy = lr[k].y - rr[k].y;
      sum2 += dy * dy;
      r.epipolar_max_px = std::max(r.epipolar_max_px, std::abs(dy));
      ++n;
    }
  }
  r.epipolar_rms_px = n ? std::sqrt(sum2 / n) : 0.;
}

}  // namespace

StereoResult CalibrateStereo(const std::vector<ViewPoints>& left,
                             const std::vector<ViewPoints>& right, const cv::Mat& K1,
                             const cv::Mat& D1, const cv::Mat& K2, const cv::Mat& D2, cv::Size size,
                             const IntrinsicsOptions& o, const std::string& pair) {
  TS_CHECK(left.size() == right.size());
  StereoResult r;
  std::vector<int> active(left.size());
  for (std::size_t i = 0; i < left.size(); ++i) active[i] = static_cast<int>(i);
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> l, rt;
  for (int round = 0;; ++round) {
    if (static_cast<int>(active.size()) < o.min_views) {
      throw Error("pair " + pair + ": only " + std::to_string(active.size()) +
                  " usable stereo views, need at least " + std::to_string(o.min_views));
    }
    obj.clear(), l.clear(), rt.clear();
    for (int i : active) {
      obj.push_back(left[i].object);
      l.push_back(left[i].image);
      rt.push_back(right[i].image);
      MatchPartnerOrder(l.back(), &rt.back());
    }
    cv::Mat k1 = K1.clone(), d1 = D1.clone(), k2 = K2.clone(), d2 = D2.clone(), E, F, per_view;
    cv::Mat R, T;
    r.rms_px = cv::stereoCalibrate(
        obj, l, rt, k1, d1, k2, d2, size, R, T, E, F, per_view,
        o.stereo_refines_intrinsics ? cv::CALIB_USE_INTRINSIC_GUESS : cv::CALIB_FIX_INTRINSIC,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-9));
    std::vector<double> errors;
    for (int k = 0; k < per_view.rows; ++k) {
      // per-view errors are given for the left and the right image; combine them.
      const double a = per_view.at<double>(k, 0), b = per_view.at<double>(k, 1);
      errors.push_back(std::sqrt(0.5 * (a * a + b * b)));
    }
    r.T_right_left = IsometryFromCv(R, T);
    r.kept = active;
    r.kept_error_px = errors;
    r.K1 = k1;
    r.D1 = d1;
    r.K2 = k2;
    r.D2 = d2;
    if (!DropOutliers(errors, round, o, &active, &r.dropped)) break;
  }
  r.baseline_mm = r.T_right_left.translation().norm();
  // The covariance of the final round's problem (the intrinsics free, as OpenCV had them; with
  // fixed intrinsics or flags the problem differs and it is not computed).
  if (o.stereo_refines_intrinsics && o.flags == 0) {
    // The world board's view (when it is one of the kept views) fixes the world frame: its
    // pose's covariance with the cameras' is kept too.
    int gauge_view = -1;
    for (std::size_t k = 0; k < r.kept.size(); ++k) {
      if (left[static_cast<std::size_t>(r.kept[k])].name == "world") gauge_view = static_cast<int>(k);
    }
    r.covariance =
        StereoCovariance(obj, l, rt, r.K1, r.D1, r.K2, r.D2, r.T_right_left, gauge_view);
    log::Debug("pair {}: covariance {} (corner noise {:.3f} px, {} residuals, {} parameters; the "
               "polish moved the cameras by up to {:.2f} sigma) {}",
               pair, r.covariance.ok ? "computed" : "not computed", r.covariance.corner_sigma_px,
               r.covariance.observations, r.covariance.free_parameters,
               r.covariance.max_polish_sigma, r.covariance.message);
  } else {
    r.covariance.message = "not computed with fixed intrinsics or calibration flags";
  }
  Rectification rect = RectifyPair(r.K1, r.D1, r.K2, r.D2, size, r.T_right_left);
  r.R1 = rect.R1, r.R2 = rect.R2, r.P1 = rect.P1, r.P2 = rect.P2, r.Q = rect.Q;
  EpipolarErrors(left, right, r);
  return r;
}

BoardPose PoseFromBoard(const ViewPoints& view, const cv::Mat& K, const cv::Mat& D) {
  cv::Mat rvec, tvec;
  cv::solvePnP(view.object, view.image, K, D, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  cv::solvePnPRefineLM(
      view.object, view.image, K, D, rvec, tvec,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-12));
  std::vector<cv::Point2f> proj;
  cv::projectPoints(view.object, rvec, tvec, K, D, proj);
  double sum2 = 0.;
  for (std::size_t i = 0; i < proj.size(); ++i)
    sum2 += std::pow(cv::norm(proj[i] - view.image[i]), 2);
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  BoardPose p;
  p.T_world_cam = IsometryFromCv(R, tvec).inverse();  // T_cam_board -> T_board_cam
  p.rms_px = std::sqrt(sum2 / std::max<std::size_t>(1, proj.size()));
  return p;
}

PairWorld PairWorldFromBoard(const ViewPoints& left, const ViewPoints& right, const cv::Mat& K1,
                             const cv::Mat& D1, const cv::Mat& K2, const cv::Mat& D2,
                             const Eigen::Isometry3d& T_right_left,
                             const std::optional<Eigen::Isometry3d>& given) {
  std::vector<cv::Point2f> nl, nr;
  cv::undistortPoints(left.image, nl, K1, D1);
  cv::undistortPoints(right.image, nr, K2, D2);
  cv::Mat P1 = cv::Mat::eye(3, 4, CV_64F), P2(3, 4, CV_64F);
  RotationCv(T_right_left).copyTo(P2.colRange(0, 3));
  TranslationCv(T_right_left).copyTo(P2.col(3));
  cv::Mat X;
  cv::triangulatePoints(P1, P2, nl, nr, X);
  X.convertTo(X, CV_64F);
  const int n = X.cols;
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (int i = 0; i < n; ++i) {
    const double w = X.at<double>(3, i);
    src.col(i) << X.at<double>(0, i) / w, X.at<double>(1, i) / w, X.at<double>(2, i) / w;
    dst.col(i) << left.object[i].x, left.object[i].y, left.object[i].z;
  }
  PairWorld out;
  if (given) {
    out.T_world_left = *given;
  } else {
    out.T_world_left.matrix() = Eigen::umeyama(src, dst, false);
  }
  double sum2 = 0.;
  for (int i = 0; i < n; ++i) {
    const double e = (out.T_world_left * Eigen::Vector3d(src.col(i)) - dst.col(i)).norm();
    sum2 += e * e;
    out.residual_max_mm = std::max(out.residual_max_mm, e);
  }
  out.residual_rms_mm = std::sqrt(sum2 / std::max(n, 1));
  return out;
}

}  // namespace tubescope
