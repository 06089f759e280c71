#include "acquisition/sim/render.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

namespace tubescope::sim {

RayGrid::RayGrid(const Intrinsics& in, int n) : intrinsics_(in), n_(n), width_(in.width) {
  xy_.resize(static_cast<std::size_t>(in.width) * in.height * n * n * 2);
  cv::parallel_for_(cv::Range(0, in.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      for (int x = 0; x < in.width; ++x) {
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            // Sample centres of an n x n grid inside the pixel (centre at integer coords).
            const double u = x - 0.5 + (sx + 0.5) / n;
            const double v = y - 0.5 + (sy + 0.5) / n;
            const Eigen::Vector2d p = in.Undistort({(u - in.cx) / in.fx, (v - in.cy) / in.fy});
            const std::size_t i =
                (static_cast<std::size_t>(y) * in.width + x) * n * n + sy * n + sx;
            xy_[2 * i] = p.x();
            xy_[2 * i + 1] = p.y();
          }
        }
      }
    }
  });
}

void RenderOptions::Check() const {
  options::ExpectInRange("supersampling", supersampling, 1, 16);
  options::ExpectPositive("exposure", exposure);
  options::ExpectNonNegative("vignetting_power", vignetting_power);
  options::ExpectNonNegative("read_noise_dn", read_noise_dn);
  options::ExpectNonNegative("full_well_e", full_well_e);
  options::ExpectNonNegative("defocus_sigma_px", defocus_sigma_px);
}

cv::Mat Render(const Scene& scene, const SimCamera& camera, const RayGrid& rays,
               const RenderOptions& o) {
  o.Check();
  const Intrinsics& in = camera.intrinsics;
  cv::Mat radiance(in.height, in.width, CV_32F);
  const Eigen::Matrix3d R = camera.T_world_cam.linear();
  const Eigen::Vector3d origin = camera.T_world_cam.translation();
  const int spp = rays.samples_per_pixel();
  const double spread = 1. / (0.5 * (in.fx + in.fy) * rays.supersampling());
  cv::parallel_for_(cv::Range(0, in.height), [&](const cv::Range& range) {
    for (int y = range.start; y < range.end; ++y) {
      float* row = radiance.ptr<float>(y);
      for (int x = 0; x < in.width; ++x) {
        double sum = 0.;
        for (int k = 0; k < spp; ++k) {
          const Eigen::Vector3d d_cam = rays.Direction(x, y, k);
          const double inv = 1. / d_cam.norm();
          const double cos_axis = d_cam.z() * inv;
          const Ray ray{origin, R * (d_cam * inv)};
          const Hit hit = scene.Cast(ray, spread);
          const double c2 = cos_axis * cos_axis;
          const double vignette =
              o.vignetting_power == 4. ? c2 * c2 : std::pow(cos_axis, o.vignetting_power);
          sum += scene.Shade(hit) * vignette;
        }
        row[x] = static_cast<float>(sum / spp);
      }
    }
  });
  if (o.defocus_sigma_px > 0.) {
    cv::GaussianBlur(radiance, radiance, cv::Size(0, 0), o.defocus_sigma_px);
  }
  cv::Mat image(in.height, in.width, CV_8U);
  cv::parallel_for_(cv::Range(0, in.height), [&](const cv::Range& range) {
    for (int y = range.start; y < range.end; ++y) {
      const float* src = radiance.ptr<float>(y);
      unsigned char* dst = image.ptr<unsigned char>(y);
      for (int x = 0; x < in.width; ++x) {
        double dn = 255. * o.exposure * src[x];
        if (o.noise) {
          const std::uint64_t h =
              Hash(o.noise_key, static_cast<std::uint64_t>(y), static_cast<std::uint64_t>(x));
          // Box-Muller from two hashed uniforms.
          const double u1 = std::max(HashUniform(h), 1e-300), u2 = HashUniform(Hash(h, 1));
          const double g = std::sqrt(-2. * std::log(u1)) * std::cos(2. * M_PI * u2);
          const double shot_var = o.full_well_e > 0. ? std::max(dn, 0.) * 255. / o.full_well_e : 0.;
          dn += g * std::sqrt(o.read_noise_dn * o.read_noise_dn + shot_var);
        }
        dst[x] = static_cast<unsigned char>(std::clamp(std::lround(dn), 0L, 255L));
      }
    }
  });
  return image;
}

double DepthAt(const Scene& scene, const SimCamera& camera, const Eigen::Vector2d& pixel) {
  const Eigen::Vector3d d_cam = camera.intrinsics.PixelRay(pixel);
  const Ray ray{camera.T_world_cam.translation(), camera.T_world_cam.linear() * d_cam};
  const Hit hit = scene.Cast(ray, 1e-4);
  if (hit.object == Hit::Object::kNone) return std::numeric_limits<double>::quiet_NaN();
  return hit.t * d_cam.z();
}

}  // namespace tubescope::sim
