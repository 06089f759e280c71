#include "analysis/tracking/stereo_tracks.h"

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>

#include <cmath>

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

StereoTracks::StereoTracks(const cv::Mat& left_reference, const cv::Mat& right_reference,
                           std::vector<cv::Point> centres,
                           const std::vector<SubsetWarp>& right_start,
                           const CameraCalibration& left, const CameraCalibration& right,
                           const TrackOptions& options, int search_px)
    : left_(left_reference, std::move(centres), options, search_px),
      left_cal_(left),
      right_cal_(right) {
  const ReferenceSubsets& ref = left_.reference();
  cross_.resize(ref.size());
  const SubsetTracker across(ref, right_reference);
  cv::parallel_for_(cv::Range(0, static_cast<int>(ref.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      const auto k = static_cast<std::size_t>(i);
      cross_[k] = across.Track(k, k < right_start.size() ? right_start[k] : SubsetWarp{},
                               search_px);
    }
  });
  std::vector<cv::Point> right_centres(ref.size());
  right_offset_.assign(ref.size(), Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const cv::Point c = ref.centre(i);
    right_centres[i] = c;  // a failed match keeps a placeholder subset, never used
    if (!cross_[i].ok()) continue;
    const Eigen::Vector2d m(c.x + cross_[i].warp.u, c.y + cross_[i].warp.v);
    right_centres[i] = {static_cast<int>(std::lround(m.x())), static_cast<int>(std::lround(m.y()))};
    right_offset_[i] = m - Eigen::Vector2d(right_centres[i].x, right_centres[i].y);
  }
  right_ = std::make_unique<CameraTracks>(right_reference, std::move(right_centres), options,
                                          search_px);
}

StereoTrackFrame StereoTracks::Next(int frame, const cv::Mat& left_image,
                                    const cv::Mat& right_image) {
  StereoTrackFrame out;
  out.frame = frame;
  out.left = left_.Next(frame, left_image);
  out.right = right_->Next(frame, right_image);
  out.world.resize(out.left.points.size());
  out.left_px.assign(out.world.size(), Eigen::Vector2d::Zero());
  out.right_px.assign(out.world.size(), Eigen::Vector2d::Zero());
  const ReferenceSubsets& lref = left_.reference();
  const ReferenceSubsets& rref = right_->reference();
  for (std::size_t i = 0; i < out.world.size(); ++i) {
    const TrackedPoint& l = out.left.points[i];
    const TrackedPoint& r = out.right.points[i];
    if (!cross_[i].ok() || !l.ok() || !r.ok()) continue;
    const cv::Point cl = lref.centre(i), cr = rref.centre(i);
    const Eigen::Vector2d& d = right_offset_[i];
    const Eigen::Vector2d right_px(cr.x + r.warp.u + (1. + r.warp.ux) * d.x() + r.warp.uy * d.y(),
                                   cr.y + r.warp.v + r.warp.vx * d.x() + (1. + r.warp.vy) * d.y());
    const Eigen::Vector2d left_px(cl.x + l.warp.u, cl.y + l.warp.v);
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
