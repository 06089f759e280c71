// A stereo pair's material points through a test, as stereo-DIC follows them: at the reference
// frame each left subset is matched across the pair once (the affine shape absorbing the views'
// difference), and the matched place gets its own subset in the right reference image. From
// then on each camera follows its own subsets against its own reference image (left: reference
// -> frame, right: reference -> frame), so the cross-pair match's bias is the same in every
// frame and leaves the displacements; each pair of positions is triangulated in the world frame
// of the calibration. A reference update moves both cameras' references to a later frame
// (the points chained through it); re-anchoring returns them to the first.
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

// Where the ray through raw pixel `px` of `camera` first meets the cylinder (world: a point on
// the axis, its unit direction, the radius), in front of the camera; nullopt when it misses.
std::optional<Eigen::Vector3d> PixelHitsCylinder(const CameraCalibration& camera,
                                                 const Eigen::Vector2d& px,
                                                 const Eigen::Vector3d& axis_point,
                                                 const Eigen::Vector3d& axis, double radius_mm);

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
  // The raw pixel positions triangulated (where `world` is set).
  std::vector<Eigen::Vector2d> left_px, right_px;
  int tracked = 0;  // points with a world position
};

// Copyable (the reference subsets are shared), so a caller can try a reference update and keep
// the state it prefers.
class StereoTracks {
 public:
  // The pair's reference images (frame `reference_frame`); `centres` the left subset centres;
  // `right_start` each subset's left -> right warp guess for the cross-pair match (searched
  // within search_px).
  StereoTracks(const cv::Mat& left_reference, const cv::Mat& right_reference,
               std::vector<cv::Point> centres, const std::vector<SubsetWarp>& right_start,
               const CameraCalibration& left, const CameraCalibration& right,
               const TrackOptions& options = {}, int search_px = 20, int reference_frame = 0);
  // The pair's images of frame `frame` (any frame; the reference frame gives zero motion).
  StereoTrackFrame Next(int frame, const cv::Mat& left_image, const cv::Mat& right_image);
  // Both cameras' references move to the last frame given to Next() (its images, its number):
  // CameraTracks::Rebase.
  void Rebase(const cv::Mat& left_image, const cv::Mat& right_image, int frame);
  // Frame `frame` (whose chained result is `chained`) tracked against the first reference
  // again, each point started where the chain found it: when that follows at least as many
  // points, the pair returns to the first reference (its chains dropped), `chained` is replaced
  // by that result and true returned; else nothing changes.
  bool Reanchor(int frame, const cv::Mat& left_image, const cv::Mat& right_image,
                StereoTrackFrame& chained);
  // Whether both cameras still track against the first reference.
  bool at_origin() const;
  // Both cameras back to the first reference as it was built (seeds included).
  void ResetToOrigin();
  const ReferenceSubsets& reference() const { return origin_left_.reference(); }
  // The reference frame's left -> right matches (one per left subset; a failed one leaves its
  // point without a world position in every frame).
  const std::vector<TrackedPoint>& cross() const { return cross_; }
  CameraTracks& left() { return left_; }
  CameraTracks& right() { return right_; }
  const CameraTracks& origin_left() const { return origin_left_; }
  const CameraTracks& origin_right() const { return origin_right_; }

 private:
  StereoTrackFrame Triangulate(int frame, CameraTrackFrame left, CameraTrackFrame right,
                               const CameraTracks& left_tracks,
                               const CameraTracks& right_tracks) const;

  CameraTracks left_;
  std::vector<TrackedPoint> cross_;
  CameraTracks right_;                       // the right reference subsets at the matches
  CameraTracks origin_left_, origin_right_;  // as they were at the first reference
  CameraCalibration left_cal_, right_cal_;
};

}  // namespace tubescope
