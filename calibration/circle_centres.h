// Perspective correction of circle-grid centres. Blob detection finds the centre of
// each disc's image, an ellipse, which is not the image of the disc's centre on an oblique
// board: the offset grows with the disc's radius squared and with the tilt (~0.05 px for the
// 18 mm discs of the small-lowres world board, the same sign over a whole view, so it biases
// the intrinsics and the poses instead of averaging out). Given the view's pose and the camera,
// the offset is exact for the undistorted image (the disc's conic mapped by the board's
// homography, its centre C^-1 (0, 0, 1)) and carried through the lens distortion.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <vector>

#include "calibration/geometric_calibration.h"

namespace tubescope {

// Per disc centre (board frame, z = 0): image of the disc's ellipse centre minus image of the
// disc's centre (px), for the board at T_cam_board (p_cam = T * p_board).
std::vector<cv::Point2d> CircleCentreOffsets(const std::vector<cv::Point3f>& centres,
                                             double diameter_mm, const cv::Mat& K,
                                             const cv::Mat& D,
                                             const Eigen::Isometry3d& T_cam_board);

// The view's detected centres with their offsets removed, the board's pose from PnP on the
// centres (twice: on the detected, then on the corrected ones). Returns the largest
// correction (px).
double CorrectCircleCentres(ViewPoints* view, double diameter_mm, const cv::Mat& K,
                            const cv::Mat& D);

}  // namespace tubescope
