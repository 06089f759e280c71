// Finding calibration boards in images: chessboards (findChessboardCorners + cornerSubPix,
// findChessboardCornersSB as fallback) and asymmetric circle grids (findCirclesGrid, with the
// clustering finder as fallback). Points are returned in the canonical order of the spec:
// the first point is the one top-left in the image, x along cols to the right.
#pragma once

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

#include "core/rig.h"

namespace tubescope {

struct DetectionOptions {
  int subpix_window = 11;       // cornerSubPix half window is subpix_window / 2
  int border_margin_px = 4;     // points closer to the image border: "partly outside"
  double max_edge_width_px = 6.;  // chessboard sharpness (estimateChessboardSharpness) above: blurred
};

struct Detection {
  bool found = false;
  std::string reason;               // why not found / rejected
  std::vector<cv::Point2f> points;  // canonical order
  double sharpness_px = 0.;         // average edge width (chessboards), 0 if unknown
};

// Object points of a board in its own frame (mm, z = 0), OpenCV order.
std::vector<cv::Point3f> BoardObjectPoints(const Board& board);

Detection DetectBoard(const cv::Mat& gray, const Board& board,
                      const DetectionOptions& options = {});

}  // namespace tubescope
