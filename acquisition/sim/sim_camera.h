// A simulated camera: OpenCV pinhole with the five-coefficient distortion model
// (k1, k2, p1, p2, k3) and a pose T_world_cam. Rays are cast through the exact model: each
// sample position is undistorted by Newton iteration to machine precision.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <string>

namespace tubescope::sim {

struct Intrinsics {
  int width = 1600, height = 1200;
  double fx = 1500., fy = 1500., cx = 800., cy = 600.;
  std::array<double, 5> dist{0., 0., 0., 0., 0.};  // k1, k2, p1, p2, k3

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("width", s.width);
    v("height", s.height);
    v("fx", s.fx);
    v("fy", s.fy);
    v("cx", s.cx);
    v("cy", s.cy);
    v("dist", s.dist);
  }

  Eigen::Matrix3d K() const;
  // Normalized undistorted (x', y') -> distorted normalized (x'', y'').
  Eigen::Vector2d Distort(const Eigen::Vector2d& xy) const;
  // Inverse of Distort by Newton iteration (converges to ~1e-15 for realistic lenses).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& xy_distorted) const;
  // Camera-frame point -> pixel (OpenCV convention: pixel centres at integer coordinates).
  Eigen::Vector2d Project(const Eigen::Vector3d& p_cam) const;
  // Pixel -> unit ray direction in the camera frame.
  Eigen::Vector3d PixelRay(const Eigen::Vector2d& pixel) const;
};

struct SimCamera {
  std::string id;
  Intrinsics intrinsics;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();

  Eigen::Vector3d center_world() const { return T_world_cam.translation(); }
  Eigen::Vector2d ProjectWorld(const Eigen::Vector3d& p_world) const {
    return intrinsics.Project(T_world_cam.inverse() * p_world);
  }
};

// Camera at `center` looking at `target`, image y axis along `down` (made perpendicular).
Eigen::Isometry3d LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& down);

}  // namespace tubescope::sim
