// A stereo pair's material points through a test: the left camera's reference subsets are
// followed in the left camera's images (reference -> frame) and in the right camera's (the same
// subsets, matched across the pair with the affine shape absorbing the views' difference), and
// each pair of positions is triangulated in the world frame of the calibration. The left-right
// correspondence of the reference frame is the right track's first frame, started from a guess
// (e.g. the reference frame's reconstructed surface projected into the right camera).
#pragma once

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <vector>

#include "analysis/tracking/camera_tracks.h"
#include "calibration/calibration.h"

namespace tubescope {

// The world point nearest both cameras' rays through raw pixels (undistorted with each camera's
// lens): the midpoint of the rays' closest approach; `gap_mm` their distance there. Nullopt when
// the rays are parallel or the point lies behind either camera.
struct RayPoint {
  Eigen::Vector3d world = Eigen::Vector3d::Zero();
  double gap_mm = 0.;
};
std::optional<RayPoint> TriangulatePixels(const CameraCalibration& left,
                                          const CameraCalibration& right,
                                          const Eigen::Vector2d& left_px,
                                          const Eigen::Vector2d& right_px);

// The reference frame's left -> right warp guesses from a fitted cylinder (world: a point on the
// axis, its direction, the radius): each left subset centre's ray meets the cylinder's near side,
// and that point projected into the right camera (its lens included) is the start. A centre
// whose ray misses the cylinder gets the warp of zero (its right track then starts far off and
// is lost unless the search finds it).
std::vector<SubsetWarp> RightStartsFromCylinder(const CameraCalibration& left,
                                                const CameraCalibration& right,
                                                const std::vector<cv::Point>& centres,
                                                const Eigen::Vector3d& axis_point,
                                                const Eigen::Vector3d& axis, double radius_mm);

struct StereoTrackFrame {
  int frame = 0;
  CameraTrackFrame left, right;
  // Per material point: its world position (mm) where both cameras followed it, else none.
  std::vector<std::optional<Eigen::Vector3d>> world;
  int tracked = 0;  // points with a world position
};

class StereoTracks {
 public:
  // `left_reference`: the left camera's reference image; `centres` its subset centres;
  // `right_start`: each subset's left -> right warp guess at the reference frame.
  StereoTracks(const cv::Mat& left_reference, std::vector<cv::Point> centres,
               std::vector<SubsetWarp> right_start, const CameraCalibration& left,
               const CameraCalibration& right, const TrackOptions& options = {},
               int search_px = 20);
  // The pair's images of frame `frame` (the reference frame's first).
  StereoTrackFrame Next(int frame, const cv::Mat& left_image, const cv::Mat& right_image);
  const ReferenceSubsets& reference() const { return left_.reference(); }

 private:
  CameraTracks left_, right_;
  CameraCalibration left_cal_, right_cal_;
};

}  // namespace tubescope
