#include "analysis/tracking/stereo_tracks.h"

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <limits>

namespace tubescope {
namespace {

// The unit ray (world) through a raw pixel of `camera`.
Eigen::Vector3d PixelRay(const CameraCalibration& camera, const Eigen::Vector2d& px) {
  std::vector<cv::Point2d> in{{px.x(), px.y()}}, out;
  cv::undistortPoints(in, out, camera.K, camera.dist);
  return (camera.T_world_cam.linear() * Eigen::Vector3d(out[0].x, out[0].y, 1.)).normalized();
}

// The near intersection of the ray o + t d (d unit) with the cylinder, t > 0.
std::optional<Eigen::Vector3d> HitCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                           const Eigen::Vector3d& c, const Eigen::Vector3d& a,
                                           double r) {
  const Eigen::Vector3d w = o - c;
  const Eigen::Vector3d dp = d - d.dot(a) * a, wp = w - w.dot(a) * a;
  const double A = dp.squaredNorm(), B = 2. * dp.dot(wp), C = wp.squaredNorm() - r * r;
  const double disc = B * B - 4. * A * C;
  if (A < 1e-12 || disc < 0.) return std::nullopt;
  const double t = (-B - std::sqrt(disc)) / (2. * A);
  if (t <= 0.) return std::nullopt;
  return o + t * d;
}

}  // namespace

std::optional<Eigen::Vector3d> PixelHitsCylinder(const CameraCalibration& camera,
                                                 const Eigen::Vector2d& px,
                                                 const Eigen::Vector3d& axis_point,
                                                 const Eigen::Vector3d& axis, double radius_mm) {
  return HitCylinder(camera.T_world_cam.translation(), PixelRay(camera, px), axis_point,
                     axis.normalized(), radius_mm);
}

std::vector<SubsetWarp> RightStartsFromCylinder(const CameraCalibration& left,
                                                const CameraCalibration& right,
                                                const std::vector<cv::Point>& centres,
                                                const Eigen::Vector3d& axis_point,
                                                const Eigen::Vector3d& axis, double radius_mm) {
  const Eigen::Vector3d a = axis.normalized();
  std::vector<SubsetWarp> out(centres.size());
  const Eigen::Isometry3d right_from_world = right.T_world_cam.inverse();
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const cv::Point c = centres[i];
    const auto p = PixelHitsCylinder(left, {c.x, c.y}, axis_point, a, radius_mm);
    if (!p) continue;
    const Eigen::Vector3d q = right_from_world * *p;
    if (q.z() <= 0.) continue;
    std::vector<cv::Point3d> object{{q.x(), q.y(), q.z()}};
    std::vector<cv::Point2d> image;
    cv::projectPoints(object, cv::Vec3d(0., 0., 0.), cv::Vec3d(0., 0., 0.), right.K, right.dist,
                      image);
    out[i].u = image[0].x - c.x;
    out[i].v = image[0].y - c.y;
  }
  return out;
}

std::optional<RayPoint> TriangulatePixels(const CameraCalibration& left,
                                          const CameraCalibration& right,
                                          const Eigen::Vector2d& left_px,
                                          const Eigen::Vector2d& right_px) {
  const Eigen::Vector3d o1 = left.T_world_cam.translation(), o2 = right.T_world_cam.translation();
  const Eigen::Vector3d d1 = PixelRay(left, left_px), d2 = PixelRay(right, right_px);
  // Closest approach of o1 + s d1 and o2 + t d2.
  const Eigen::Vector3d w = o1 - o2;
  const double b = d1.dot(d2), d = d1.dot(w), e = d2.dot(w), den = 1. - b * b;
  if (den < 1e-12) return std::nullopt;
  const double s = (b * e - d) / den, t = (e - b * d) / den;
  if (s <= 0. || t <= 0.) return std::nullopt;
  const Eigen::Vector3d p1 = o1 + s * d1, p2 = o2 + t * d2;
  return RayPoint{0.5 * (p1 + p2), (p1 - p2).norm()};
}

namespace {

// The reference frame's left -> right matches of `left`'s subsets (into `cross`) and the right
// anchors there (NaN where the match failed).
std::vector<Eigen::Vector2d> MatchAcross(const CameraTracks& left, const cv::Mat& right_reference,
                                         const std::vector<SubsetWarp>& right_start, int search_px,
                                         std::vector<TrackedPoint>& cross) {
  const ReferenceSubsets& ref = left.reference();
  cross.resize(ref.size());
  const SubsetTracker across(ref, right_reference, false);
  cv::parallel_for_(cv::Range(0, static_cast<int>(ref.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      const auto k = static_cast<std::size_t>(i);
      cross[k] = across.Track(k, k < right_start.size() ? right_start[k] : SubsetWarp{}, search_px);
    }
  });
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector2d> anchors(ref.size(), Eigen::Vector2d(nan, nan));
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (cross[i].ok()) anchors[i] = left.Position(i, cross[i].warp);
  }
  return anchors;
}

// Warps that start each point of `origin` (tracks at the first reference) at `positions` (px of
// the frame) where `world` has the point, its last good warp elsewhere.
std::vector<SubsetWarp> StartsAt(const CameraTracks& origin,
                                 const std::vector<std::optional<Eigen::Vector3d>>& world,
                                 const std::vector<Eigen::Vector2d>& positions) {
  std::vector<SubsetWarp> out = origin.seeds();
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Eigen::Vector2d& a = origin.chain().anchors[i];
    if (!world[i] || !a.allFinite()) continue;
    out[i] = SubsetWarp{};
    out[i].u = positions[i].x() - a.x();
    out[i].v = positions[i].y() - a.y();
  }
  return out;
}

}  // namespace

StereoTracks::StereoTracks(const cv::Mat& left_reference, const cv::Mat& right_reference,
                           std::vector<cv::Point> centres,
                           const std::vector<SubsetWarp>& right_start,
                           const CameraCalibration& left, const CameraCalibration& right,
                           const TrackOptions& options, int search_px, int reference_frame)
    : left_(left_reference, std::move(centres), options, search_px, reference_frame),
      right_(right_reference, MatchAcross(left_, right_reference, right_start, search_px, cross_),
             options, search_px, reference_frame),
      origin_left_(left_),
      origin_right_(right_),
      left_cal_(left),
      right_cal_(right) {}

bool StereoTracks::at_origin() const {
  return left_.chain().reference_frame == origin_left_.chain().reference_frame &&
         right_.chain().reference_frame == origin_right_.chain().reference_frame;
}

void StereoTracks::ResetToOrigin() {
  left_ = origin_left_;
  right_ = origin_right_;
}

void StereoTracks::Rebase(const cv::Mat& left_image, const cv::Mat& right_image, int frame) {
  left_.Rebase(left_image, frame);
  right_.Rebase(right_image, frame);
}

StereoTrackFrame StereoTracks::Next(int frame, const cv::Mat& left_image,
                                    const cv::Mat& right_image) {
  CameraTrackFrame l = left_.Next(frame, left_image);
  CameraTrackFrame r = right_.Next(frame, right_image);
  return Triangulate(frame, std::move(l), std::move(r), left_, right_);
}

bool StereoTracks::Reanchor(int frame, const cv::Mat& left_image, const cv::Mat& right_image,
                            StereoTrackFrame& chained) {
  CameraTracks left = origin_left_, right = origin_right_;
  left.set_seeds(StartsAt(left, chained.world, chained.left_px));
  right.set_seeds(StartsAt(right, chained.world, chained.right_px));
  CameraTrackFrame l = left.Next(frame, left_image);
  CameraTrackFrame r = right.Next(frame, right_image);
  StereoTrackFrame out = Triangulate(frame, std::move(l), std::move(r), left, right);
  if (out.tracked < chained.tracked) return false;
  left_ = std::move(left);
  right_ = std::move(right);
  chained = std::move(out);
  return true;
}

StereoTrackFrame StereoTracks::Triangulate(int frame, CameraTrackFrame left, CameraTrackFrame right,
                                           const CameraTracks& left_tracks,
                                           const CameraTracks& right_tracks) const {
  StereoTrackFrame out;
  out.frame = frame;
  out.left = std::move(left);
  out.right = std::move(right);
  out.world.resize(out.left.points.size());
  out.left_px.assign(out.world.size(), Eigen::Vector2d::Zero());
  out.right_px.assign(out.world.size(), Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i < out.world.size(); ++i) {
    const TrackedPoint& l = out.left.points[i];
    const TrackedPoint& r = out.right.points[i];
    if (!cross_[i].ok() || !l.ok() || !r.ok()) continue;
    const Eigen::Vector2d left_px = left_tracks.Position(i, l.warp);
    const Eigen::Vector2d right_px = right_tracks.Position(i, r.warp);
    const auto p = TriangulatePixels(left_cal_, right_cal_, left_px, right_px);
    if (!p) continue;
    out.world[i] = p->world;
    out.left_px[i] = left_px;
    out.right_px[i] = right_px;
    ++out.tracked;
  }
  return out;
}

}  // namespace tubescope
