#include "calibration/board_detection.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <utility>

#include <fmt/core.h>

#include "core/record/board_layout.h"

namespace tubescope {

std::vector<cv::Point3f> BoardObjectPoints(const Board& b) {
  std::vector<cv::Point3f> pts;
  for (const Eigen::Vector3d& p : BoardPoints(b)) {
    pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                     static_cast<float>(p.z()));
  }
  return pts;
}

std::vector<cv::Point3f> DetectedObjectPoints(const Detection& d, const Board& board) {
  const std::vector<cv::Point3f> all = BoardObjectPoints(board);
  std::vector<cv::Point3f> out;
  for (int id : d.point_ids) out.push_back(all.at(static_cast<std::size_t>(id)));
  return out;
}

void KeepCommonPoints(Detection* a, Detection* b) {
  auto keep = [](Detection* d, const std::vector<int>& other) {
    std::vector<cv::Point2f> pts;
    std::vector<int> ids;
    for (std::size_t k = 0; k < d->point_ids.size(); ++k) {
      if (std::find(other.begin(), other.end(), d->point_ids[k]) != other.end()) {
        pts.push_back(d->points[k]);
        ids.push_back(d->point_ids[k]);
      }
    }
    d->points = std::move(pts);
    d->point_ids = std::move(ids);
  };
  const std::vector<int> ids_a = a->point_ids;
  keep(a, b->point_ids);
  keep(b, ids_a);
}

namespace {

// The detectors may number from the opposite end (a 180 degree relabelling, a symmetry of
// every board whose numbering is ambiguous). Make the board's x axis (along a row) point
// right and its y axis (along a column) point down in the image, as far as they can.
void Canonicalize(std::vector<cv::Point2f>* pts, const Board& b) {
  const std::vector<cv::Point2f>& p = *pts;
  const cv::Point2f ax = p[b.cols - 1] - p[0];
  const cv::Point2f ay = p[static_cast<std::size_t>(b.rows - 1) * b.cols] - p[0];
  if (ax.x + ay.y < 0.f) std::reverse(pts->begin(), pts->end());
}

}  // namespace

namespace {
double DisplacementSpread(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b,
                          bool reversed) {
  const std::size_t n = a.size();
  cv::Point2d mean(0., 0.);
  std::vector<cv::Point2d> d(n);
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Point2f q = reversed ? b[n - 1 - i] : b[i];
    d[i] = cv::Point2d(q.x - a[i].x, q.y - a[i].y);
    mean += d[i];
  }
  mean *= 1. / static_cast<double>(n);
  double s = 0.;
  for (const auto& v : d) s += (v.x - mean.x) * (v.x - mean.x) + (v.y - mean.y) * (v.y - mean.y);
  return s;
}
}  // namespace

void MatchPartnerOrder(const std::vector<cv::Point2f>& reference,
                       std::vector<cv::Point2f>* partner) {
  if (reference.size() != partner->size() || reference.empty()) return;
  if (DisplacementSpread(reference, *partner, true) <
      DisplacementSpread(reference, *partner, false)) {
    std::reverse(partner->begin(), partner->end());
  }
}

namespace {

// One chessboard or asymmetric circle grid (dark discs) in an 8-bit grey image.
// The mask (255) of the image's largest region brighter than `threshold`, closed by a disc `k`
// px wide, with its holes (the board's dots) filled; empty when there is none.
cv::Mat LargestBrightRegion(const cv::Mat& gray, int k, double threshold) {
  cv::Mat bright;
  cv::threshold(gray, bright, threshold, 255, cv::THRESH_BINARY);
  cv::morphologyEx(bright, bright, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k | 1, k | 1)));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(bright, labels, stats, centroids);
  int best = 0;
  for (int i = 1; i < n; ++i) {
    if (best == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) {
      best = i;
    }
  }
  if (best == 0) return cv::Mat();
  // Its outline filled: dots wider than the disc are inside the board too.
  std::vector<std::vector<cv::Point>> outline;
  cv::findContours(cv::Mat(labels == best), outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::Mat region = cv::Mat::zeros(gray.size(), CV_8U);
  cv::drawContours(region, outline, -1, cv::Scalar(255), cv::FILLED);
  return region;
}

// The grey levels that split the image into bright and dark: Otsu's threshold, and Otsu's
// threshold of the pixels above it (a board brighter than a lamp's spot on the wall beside it,
// which the first joins to the board).
std::vector<double> BrightThresholds(const cv::Mat& gray) {
  cv::Mat ignored;
  const double t1 = cv::threshold(gray, ignored, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  std::vector<double> out{t1};
  cv::Mat above;
  gray.copyTo(above);
  above.setTo(cv::Scalar(t1), gray <= t1);  // the dark part folded onto the threshold
  const double t2 = cv::threshold(above, ignored, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  if (t2 > t1 + 1.) out.push_back(t2);
  return out;
}

// The four corners of an upright quadrilateral region (the board, held roughly level): the
// points of its outline farthest towards top left, top right, bottom right and bottom left.
std::vector<cv::Point2f> RegionCorners(const cv::Mat& region) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(region.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  if (contours.empty()) return {};
  const auto largest = std::max_element(contours.begin(), contours.end(), [](auto& a, auto& b) {
    return cv::contourArea(a) < cv::contourArea(b);
  });
  std::vector<cv::Point2f> corners;
  for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const auto far = std::max_element(largest->begin(), largest->end(), [&](auto& a, auto& b) {
      return sx * a.x + sy * a.y < sx * b.x + sy * b.y;
    });
    corners.emplace_back(static_cast<float>(far->x), static_cast<float>(far->y));
  }
  return corners;
}

// The grid found in the board's region seen front on: the region's outline warped to a
// rectangle (sides the outline's longer ones), the grid searched there, its centres mapped back
// and each replaced by the nearest blob of the image itself (the centre a direct search gives).
bool FindCirclesGridFrontOn(const cv::Mat& gray, const cv::Mat& region, const cv::Size& size,
                            std::vector<cv::Point2f>& points) {
  const std::vector<cv::Point2f> c = RegionCorners(region);
  if (c.size() != 4) return false;
  auto length = [&](int a, int b) { return std::hypot(c[a].x - c[b].x, c[a].y - c[b].y); };
  const float w = static_cast<float>(std::max(length(0, 1), length(2, 3)));
  const float h = static_cast<float>(std::max(length(1, 2), length(3, 0)));
  const std::vector<cv::Point2f> front{{0.f, 0.f}, {w, 0.f}, {w, h}, {0.f, h}};
  const cv::Mat H = cv::getPerspectiveTransform(c, front);
  cv::Mat masked(gray.size(), gray.type(), cv::Scalar(255)), warped;
  gray.copyTo(masked, region);
  cv::warpPerspective(masked, warped, H, cv::Size(static_cast<int>(w), static_cast<int>(h)),
                      cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(255));
  std::vector<cv::Point2f> found;
  if (!cv::findCirclesGrid(warped, size, found, cv::CALIB_CB_ASYMMETRIC_GRID)) return false;
  cv::perspectiveTransform(found, points, H.inv());
  std::vector<cv::KeyPoint> blobs;
  cv::SimpleBlobDetector::create()->detect(masked, blobs);
  for (cv::Point2f& p : points) {
    double best = 1e30;
    cv::Point2f at = p;
    for (const cv::KeyPoint& b : blobs) {
      const double d = std::hypot(b.pt.x - p.x, b.pt.y - p.y);
      if (d < best && d < 0.5 * b.size) best = d, at = b.pt;
    }
    if (best > 1e29) return false;  // no blob of its own: not a centre to calibrate with
    p = at;
  }
  return true;
}

// An asymmetric circle grid's centres: OpenCV's grid search, then with its clustering, then in
// the board's bright region seen front on (strong perspective before a speckled background).
bool FindCirclesGrid(const cv::Mat& gray, const cv::Size& size, std::vector<cv::Point2f>& points) {
  auto find = [&](const cv::Mat& image) {
    return cv::findCirclesGrid(image, size, points, cv::CALIB_CB_ASYMMETRIC_GRID) ||
           cv::findCirclesGrid(image, size, points,
                               cv::CALIB_CB_ASYMMETRIC_GRID | cv::CALIB_CB_CLUSTERING);
  };
  if (find(gray)) return true;
  // Closing discs from small (a speckled wall's bright specks stay apart) to large (big dots),
  // at each bright threshold.
  for (double t : BrightThresholds(gray)) {
    for (int k : {gray.cols / 100, gray.cols / 60, gray.cols / 30}) {
      const cv::Mat region = LargestBrightRegion(gray, std::max(5, k), t);
      if (!region.empty() && FindCirclesGridFrontOn(gray, region, size, points)) return true;
    }
  }
  return false;
}

Detection DetectPattern(const cv::Mat& gray, const Board& board, const DetectionOptions& o) {
  Detection d;
  const cv::Size size(board.cols, board.rows);
  if (board.type == BoardType::kChessboard) {
    bool ok = cv::findChessboardCorners(
        gray, size, d.points, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (ok) {
      cv::Mat refine = gray;
      if (o.subpix_smoothing_px > 0.) {
        gray.convertTo(refine, CV_32F);
        cv::GaussianBlur(refine, refine, cv::Size(0, 0), o.subpix_smoothing_px);
      }
      cv::cornerSubPix(refine, d.points, cv::Size(o.subpix_half_window, o.subpix_half_window),
                       cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 60, 1e-4));
    } else {
      ok = cv::findChessboardCornersSB(gray, size, d.points,
                                       cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_ACCURACY);
    }
    if (!ok) {
      d.message =
          fmt::format("board not found (chessboard {}x{} inner corners)", board.cols, board.rows);
      return d;
    }
    const cv::Scalar sharp = cv::estimateChessboardSharpness(gray, size, d.points);
    d.sharpness_px = sharp[0];
    if (d.sharpness_px > o.max_edge_width_px) {
      d.message = fmt::format("blurred (edge width {:.1f} px > {:.1f} px)", d.sharpness_px,
                              o.max_edge_width_px);
      d.points.clear();
      return d;
    }
  } else {
    if (!FindCirclesGrid(gray, size, d.points)) {
      d.message =
          fmt::format("board not found (asymmetric circle grid {}x{})", board.cols, board.rows);
      return d;
    }
  }
  for (const cv::Point2f& p : d.points) {
    if (p.x < o.border_margin_px || p.y < o.border_margin_px ||
        p.x > gray.cols - 1 - o.border_margin_px || p.y > gray.rows - 1 - o.border_margin_px) {
      d.message = "board partly outside the image";
      d.points.clear();
      return d;
    }
  }
  Canonicalize(&d.points, board);
  d.ok = true;
  d.patterns_found = 1;
  for (int k = 0; k < static_cast<int>(d.points.size()); ++k) d.point_ids.push_back(k);
  return d;
}

}  // namespace

void DetectionOptions::Check() const {
  options::ExpectInRange("subpix_half_window", subpix_half_window, 1, 50);
  options::ExpectNonNegative("border_margin_px", border_margin_px);
  options::ExpectPositive("max_edge_width_px", max_edge_width_px);
  options::ExpectInRange("subpix_smoothing_px", subpix_smoothing_px, 0., 5.);
}

Detection DetectBoard(const cv::Mat& gray_in, const Board& board, const DetectionOptions& o) {
  cv::Mat gray = gray_in;
  if (gray.channels() != 1) cv::cvtColor(gray_in, gray, cv::COLOR_BGR2GRAY);
  if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U, gray.depth() == CV_16U ? 1. / 256. : 1.);
  if (board.type != BoardType::kDualCircles) return DetectPattern(gray, board, o);
  Board grid = board;
  grid.type = BoardType::kCirclesAsymmetric;
  cv::Mat inverted;
  cv::bitwise_not(gray, inverted);
  const Detection white = DetectPattern(inverted, grid, o), black = DetectPattern(gray, grid, o);
  Detection d;
  const int n = PatternPointCount(board);
  for (const auto& [part, offset] : {std::pair{&white, 0}, std::pair{&black, n}}) {
    if (!part->ok) continue;
    ++d.patterns_found;
    for (std::size_t k = 0; k < part->points.size(); ++k) {
      d.points.push_back(part->points[k]);
      d.point_ids.push_back(part->point_ids[k] + offset);
    }
  }
  d.ok = d.patterns_found > 0;
  if (!white.ok) d.message = "white-on-black pattern: " + white.message;
  if (!black.ok) {
    d.message +=
        (d.message.empty() ? "" : "; ") + std::string("black-on-white pattern: ") + black.message;
  }
  return d;
}

}  // namespace tubescope
