#include "reports/radial_map_render.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>

#include <fmt/core.h>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace tubescope {

TriangleMesh InReferenceFrame(const TriangleMesh& mesh, const SpecimenFrame& current,
                              const SpecimenFrame& reference, double reference_radius_mm) {
  TriangleMesh out = mesh;
  const Eigen::Isometry3f T =
      (reference.T_specimen_world * current.T_specimen_world.inverse()).cast<float>();
  for (Eigen::Vector3f& v : out.vertices) v = T * v;
  SetRadialDeviation(out, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), reference_radius_mm);
  return out;
}

BulgePeak FindBulgePeak(const RadialMap& map, double significant_mm) {
  BulgePeak peak;
  double best = -1e30;
  for (int r = 2; r + 2 < map.rows; ++r) {
    for (int c = 0; c < map.cols; ++c) {
      double s = 0.;
      int filled = 0;
      for (int dr = -2; dr <= 2; ++dr) {
        for (int dc = -2; dc <= 2; ++dc) {
          const float v = map.at(r + dr, (c + dc + map.cols) % map.cols);  // angle wraps
          if (std::isfinite(v)) {
            s += v;
            ++filled;
          }
        }
      }
      if (filled < 20 || !std::isfinite(map.at(r, c))) continue;
      if (s / filled > best) {
        best = s / filled;
        peak = {true, false, best, map.Height(r), map.Angle(c)};
      }
    }
  }
  if (!peak.ok) return peak;
  peak.significant = peak.amplitude_mm >= significant_mm;
  // The angle: a bulge's angular profile is broad and flat-topped (a ring plus a lobe), so
  // the arg-max is at the mercy of 0.1 mm of noise. The lobe's direction comes from a least
  // squares fit of a0 + a1 cos t + b1 sin t + a2 cos 2t + b2 sin 2t (the second harmonic
  // takes up ovalization) to the bins of the peak's rows, which works on partial coverage.
  const int r0 = static_cast<int>((peak.height_mm - map.height0_mm) / map.height_step_mm);
  Eigen::Matrix<double, 5, 5> A = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> b = Eigen::Matrix<double, 5, 1>::Zero();
  int n = 0;
  for (int r = std::max(0, r0 - 2); r <= std::min(map.rows - 1, r0 + 2); ++r) {
    for (int c = 0; c < map.cols; ++c) {
      const float v = map.at(r, c);
      if (!std::isfinite(v)) continue;
      const double t = map.Angle(c) * M_PI / 180.;
      Eigen::Matrix<double, 5, 1> row;
      row << 1., std::cos(t), std::sin(t), std::cos(2. * t), std::sin(2. * t);
      A += row * row.transpose();
      b += row * v;
      ++n;
    }
  }
  if (n >= 20) {
    const Eigen::Matrix<double, 5, 1> x = A.ldlt().solve(b);
    if (x.allFinite() && std::hypot(x[1], x[2]) > 1e-6) {
      double a = std::atan2(x[2], x[1]) * 180. / M_PI;
      peak.angle_deg = a < 0. ? a + 360. : a;
    }
  }
  return peak;
}

namespace {

// Blue (inward) - white - red (outward), t in [-1, 1]; BGR.
cv::Vec3b Diverging(double t) {
  t = std::clamp(t, -1., 1.);
  const cv::Vec3d white(247, 247, 247), red(38, 24, 178), blue(172, 102, 33);
  const cv::Vec3d c = t >= 0. ? white + t * (red - white) : white + (-t) * (blue - white);
  return cv::Vec3b(static_cast<uchar>(c[0]), static_cast<uchar>(c[1]), static_cast<uchar>(c[2]));
}

}  // namespace

namespace {

// The map with its axes and colour bar; `top`, `left`, `h` give where the grid was drawn.
cv::Mat RenderGrid(const RadialMap& map, double range, const std::string& unit, int* left_out,
                   int* top_out, int* cell_w_out, int* cell_h_out) {
  const int cell_w = 3, cell_h = std::max(1, 600 / std::max(1, map.rows));
  const int left = 70, top = 56, bar_w = 20;
  const int w = map.cols * cell_w, h = map.rows * cell_h;
  cv::Mat img(h + top + 60, w + left + 130, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Vec3b grey(200, 200, 200);
  for (int r = 0; r < map.rows; ++r) {
    for (int c = 0; c < map.cols; ++c) {
      const float v = map.at(r, c);
      const cv::Vec3b col = std::isfinite(v) ? Diverging(v / range) : grey;
      const int y0 = top + (map.rows - 1 - r) * cell_h;  // height upwards
      cv::rectangle(img, cv::Rect(left + c * cell_w, y0, cell_w, cell_h), cv::Scalar(col), -1);
    }
  }
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar black(0, 0, 0);
  cv::rectangle(img, cv::Rect(left, top, w, h), black, 1);
  for (int a = 0; a <= 360; a += 90) {
    const int x = left + static_cast<int>(a / map.angle_step_deg * cell_w);
    cv::line(img, {x, top + h}, {x, top + h + 5}, black);
    cv::putText(img, fmt::format("{}", a), {x - 10, top + h + 20}, font, 0.4, black);
  }
  cv::putText(img, "angle from the laser axis X towards Z (deg)", {left, top + h + 42}, font, 0.45,
              black);
  for (int r = 0; r <= map.rows; r += std::max(1, map.rows / 6)) {
    const int y = top + h - r * cell_h;
    cv::putText(img, fmt::format("{:.0f}", map.height0_mm + r * map.height_step_mm), {8, y + 4},
                font, 0.4, black);
  }
  cv::putText(img, "height mm", {8, top - 10}, font, 0.45, black);
  const int bx = left + w + 25;  // the colour bar
  for (int y = 0; y < h; ++y) {
    const double t = 1. - 2. * y / std::max(1, h - 1);
    cv::line(img, {bx, top + y}, {bx + bar_w, top + y}, cv::Scalar(Diverging(t)));
  }
  cv::rectangle(img, cv::Rect(bx, top, bar_w, h), black, 1);
  cv::putText(img, fmt::format("+{:.3g}", range), {bx + bar_w + 4, top + 8}, font, 0.4, black);
  cv::putText(img, "0", {bx + bar_w + 4, top + h / 2 + 4}, font, 0.4, black);
  cv::putText(img, fmt::format("-{:.3g}", range), {bx + bar_w + 4, top + h}, font, 0.4, black);
  cv::putText(img, unit, {bx, top - 10}, font, 0.45, black);
  *left_out = left;
  *top_out = top;
  *cell_w_out = cell_w;
  *cell_h_out = cell_h;
  return img;
}

}  // namespace

cv::Mat RenderAngleHeightMap(const RadialMap& map, double range, const std::string& unit,
                             const std::string& caption) {
  int left = 0, top = 0, cw = 0, ch = 0;
  cv::Mat img = RenderGrid(map, range, unit, &left, &top, &cw, &ch);
  cv::putText(img, caption, {left, top - 34}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  return img;
}

cv::Mat RenderRadialMap(const RadialMap& map, double range_mm, const BulgePeak& peak) {
  int left = 0, top = 0, cell_w = 0, cell_h = 0;
  cv::Mat img = RenderGrid(map, range_mm, "mm", &left, &top, &cell_w, &cell_h);
  const int h = map.rows * cell_h;
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar black(0, 0, 0);
  if (peak.ok && !peak.significant) {
    cv::putText(img, fmt::format("no bulge (largest {:+.2f} mm)", peak.amplitude_mm),
                {left, top - 34}, font, 0.5, black);
  } else if (peak.ok) {
    const int px = left + static_cast<int>(peak.angle_deg / map.angle_step_deg * cell_w);
    const int py =
        top + h - static_cast<int>((peak.height_mm - map.height0_mm) / map.height_step_mm * cell_h);
    cv::circle(img, {px, py}, 10, black, 2);
    cv::putText(img,
                fmt::format("peak {:+.2f} mm at {:.0f} mm, {:.0f} deg", peak.amplitude_mm,
                            peak.height_mm, peak.angle_deg),
                {left, top - 34}, font, 0.5, black);
  }
  return img;
}

void WritePng(const std::filesystem::path& file, const cv::Mat& image) {
  WriteAtomically(file, [&](const std::filesystem::path& tmp) {
    if (!cv::imwrite(tmp.string(), image)) throw Error(file.string() + ": cannot write PNG");
  });
}

}  // namespace tubescope
