// Finding calibration boards in images: chessboards (findChessboardCorners + cornerSubPix,
// findChessboardCornersSB as fallback) and asymmetric circle grids (findCirclesGrid, with the
// clustering finder as fallback). Points are returned in the canonical order of the spec:
// the first point is the one top-left in the image, x along cols to the right.
#pragma once

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

#include "core/record/rig.h"
#include "core/util/options.h"

namespace tubescope {

struct DetectionOptions {
  // cornerSubPix half window (OpenCV's winSize): 5 = an 11x11 window. OpenCV's stereo sample
  // uses 11 (23x23), which pulls corners on steep views of small boards.
  int subpix_half_window = 5;
  int border_margin_px = 4;  // points closer to the image border: "partly outside"
  // Chessboard sharpness (estimateChessboardSharpness): an average edge wider than this (px)
  // is a blurred view.
  double max_edge_width_px = 6.;
  // Gaussian smoothing (sigma, px) of the image cornerSubPix refines in (0: none). On sharp
  // images an edge spans about one pixel and cornerSubPix's result depends on where the corner
  // falls inside its pixel (docs/calibration.md); smoothing keeps a chessboard corner where it
  // is (the pattern is point-symmetric about it) and removes that bias.
  double subpix_smoothing_px = 1.5;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("subpix_half_window", s.subpix_half_window);
    v("border_margin_px", s.border_margin_px);
    v("max_edge_width_px", s.max_edge_width_px);
    v("subpix_smoothing_px", s.subpix_smoothing_px);
  }
  void Check() const;
};

struct Detection {
  bool ok = false;
  std::string message;              // why not ok / rejected (or, ok, what was missing)
  std::vector<cv::Point2f> points;  // canonical order
  std::vector<int> point_ids;       // index of each point in BoardObjectPoints(board)
  int patterns_found = 0;           // dual_circles: 1 when one of the two patterns is hidden
  double sharpness_px = 0.;         // average edge width (chessboards), 0 if unknown
};

// Object points of a board in its own frame (mm, z = 0), OpenCV order.
std::vector<cv::Point3f> BoardObjectPoints(const Board& board);

// dual_circles: each pattern is searched for on its own (the white-on-black one in the inverted
// image); found when at least one is complete, with the points of the pattern(s) found.
Detection DetectBoard(const cv::Mat& gray, const Board& board,
                      const DetectionOptions& options = {});

// The object points of the board points a detection found, in its order.
std::vector<cv::Point3f> DetectedObjectPoints(const Detection& d, const Board& board);
// Keeps in both detections only the points both found (same order in both).
void KeepCommonPoints(Detection* a, Detection* b);

// For a stereo view: if the partner image's points are numbered from the opposite end
// (possible when the board is held rotated by about 90 degrees), reverse them. Correct
// correspondences have a nearly constant displacement between the two images; the wrong
// numbering does not.
void MatchPartnerOrder(const std::vector<cv::Point2f>& reference,
                       std::vector<cv::Point2f>* partner);

}  // namespace tubescope
