// Image formation for the simulated rig: rays through the exact distortion model,
// n x n supersampling, Lambertian shading, natural vignetting, signal-dependent Gaussian
// sensor noise (shot + read), optional defocus blur, 8-bit quantization.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <vector>

#include "acquisition/sim/scene.h"
#include "acquisition/sim/sim_camera.h"
#include "core/util/options.h"

namespace tubescope::sim {

struct RenderOptions {
  int supersampling = 2;         // n x n samples per pixel (box filter)
  double exposure = 1.05;        // full scale (255 DN) per unit radiance
  double vignetting_power = 4.;  // cos^n of the angle off the optical axis (4 = natural)
  double read_noise_dn = 1.0;    // Gaussian read noise, DN
  double full_well_e = 10000.;   // electrons at 255 DN (shot noise); 0 = no shot noise
  double defocus_sigma_px = 0.;  // Gaussian blur of the optical image, px (0 = sharp)
  bool noise = true;
  std::uint64_t noise_key = 0;  // seed for the sensor noise (same key, same image)

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("supersampling", s.supersampling);
    v("exposure", s.exposure);
    v("vignetting_power", s.vignetting_power);
    v("read_noise_dn", s.read_noise_dn);
    v("full_well_e", s.full_well_e);
    v("defocus_sigma_px", s.defocus_sigma_px);
    v("noise", s.noise);
    v("noise_key", s.noise_key);
  }
  void Check() const;
};

// Undistorted ray directions of every sample of an image, computed once per camera.
class RayGrid {
 public:
  RayGrid(const Intrinsics& intrinsics, int supersampling);
  int samples_per_pixel() const { return n_ * n_; }
  int supersampling() const { return n_; }
  // Camera-frame direction (not normalized; z = 1) of sample k of pixel (x, y).
  Eigen::Vector3d Direction(int x, int y, int k) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * n_ * n_ + k;
    return {xy_[2 * i], xy_[2 * i + 1], 1.};
  }
  const Intrinsics& intrinsics() const { return intrinsics_; }

 private:
  Intrinsics intrinsics_;
  int n_ = 2;
  int width_ = 0;
  std::vector<double> xy_;
};

// Renders the scene as seen by `camera` (mono 8-bit). Multi-threaded over rows.
cv::Mat Render(const Scene& scene, const SimCamera& camera, const RayGrid& rays,
               const RenderOptions& options);

// Depth (distance along the optical axis, mm) of the nearest surface through the exact ray
// of a pixel position, or NaN; used by the tests against analytic intersections.
double DepthAt(const Scene& scene, const SimCamera& camera, const Eigen::Vector2d& pixel);

}  // namespace tubescope::sim
