#include "analysis/stagger/learned_stagger.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/core.h>
#include <Eigen/Geometry>

#include "analysis/fit/circle_fit.h"
#include "analysis/stagger/stagger_net.h"

namespace tubescope {
namespace {

Eigen::Vector3d CircleOf(const StaggerCloud& c) {
  KasaCircle kasa;
  for (const auto* set : {&c.reference, &c.moved}) {
    for (const Eigen::Vector3f& p : *set) kasa.Add({p.x(), p.z()});
  }
  return kasa.Solve(1.);
}

void Append(const std::vector<Eigen::Vector3f>& pts, float sign, int n, const Eigen::Vector3d& c,
            double h_mid, std::mt19937& rng, StaggerNetInput& in) {
  std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f& p =
        pts[pts.size() >= static_cast<std::size_t>(n) ? pick(rng) : i % pts.size()];
    const double dx = p.x() - c.x(), dz = p.z() - c.y();
    const double r = std::hypot(dx, dz);
    in.xyz.insert(in.xyz.end(),
                  {static_cast<float>(dx / c.z()), static_cast<float>((p.y() - h_mid) / c.z()),
                   static_cast<float>(dz / c.z())});
    // The residual also as a horizontal vector (residual times the radial direction): a pair's
    // shift is, to first order, the mean of these over its arc, which pooling can average.
    const double e = (r - c.z()) / kResidualScaleMm, ux = dx / std::max(r, 1e-9),
                 uz = dz / std::max(r, 1e-9);
    in.features.insert(in.features.end(), {sign, static_cast<float>(e), static_cast<float>(e * ux),
                                           static_cast<float>(e * uz), static_cast<float>(ux),
                                           static_cast<float>(uz)});
  }
}

// Radial displacement of a Gaussian bump (amplitude a at angle t0, height h0, widths in mm).
struct Bump {
  double a = 0., t0 = 0., h0 = 0., width = 1.;
  double At(double t, double r, double h) const {
    const double dt = std::remainder(t - t0, 2. * std::numbers::pi) * r;
    return a * std::exp(-(dt * dt + (h - h0) * (h - h0)) / (2. * width * width));
  }
};

// The cloud with pair B moved by `shift`, then both rotated by `rot` about the vertical
// through the frame's origin (a shift rotates with it: translation does not depend on the axis).
StaggerCloud RotatedAndMoved(const StaggerCloud& c, const Eigen::Matrix2d& rot,
                             const Eigen::Vector2d& shift) {
  StaggerCloud out;
  auto put = [&](const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector2d& by,
                 std::vector<Eigen::Vector3f>& to) {
    to.reserve(pts.size());
    for (const Eigen::Vector3f& p : pts) {
      const Eigen::Vector2d q = rot * (Eigen::Vector2d(p.x(), p.z()) + by);
      to.emplace_back(static_cast<float>(q.x()), p.y(), static_cast<float>(q.y()));
    }
  };
  put(c.reference, Eigen::Vector2d::Zero(), out.reference);
  put(c.moved, shift, out.moved);
  return out;
}

}  // namespace

StaggerCloud ToStaggerFrame(const std::vector<Eigen::Vector3f>& pair_a,
                            const std::vector<Eigen::Vector3f>& pair_b, const Eigen::Vector3d& base,
                            const Eigen::Vector3d& up_in, const StaggerOptions& band) {
  const Eigen::Vector3d up = up_in.normalized();
  const HorizontalBasis b = HorizontalBasisOf(up);
  StaggerCloud out;
  auto add = [&](const std::vector<Eigen::Vector3f>& pts, std::vector<Eigen::Vector3f>& to) {
    for (const Eigen::Vector3f& pf : pts) {
      const Eigen::Vector3d d = pf.cast<double>() - base;
      const double h = d.dot(up);
      if (h < band.from_height_mm || h > band.to_height_mm) continue;
      to.emplace_back(d.dot(b.ex), h, d.dot(b.ez));
    }
  };
  add(pair_a, out.reference);
  add(pair_b, out.moved);
  return out;
}

Eigen::Vector3d StaggerFrameToWorld(const Eigen::Vector2d& s, const Eigen::Vector3d& up) {
  const HorizontalBasis b = HorizontalBasisOf(up);
  return s.x() * b.ex + s.y() * b.ez;
}

Eigen::Vector2d WorldToStaggerFrame(const Eigen::Vector3d& s, const Eigen::Vector3d& up) {
  const HorizontalBasis b = HorizontalBasisOf(up);
  return {s.dot(b.ex), s.dot(b.ez)};
}

StaggerNetInput MakeNetInput(const StaggerCloud& cloud, int points_per_pair, std::mt19937& rng) {
  StaggerNetInput in;
  if (cloud.reference.empty() || cloud.moved.empty()) return in;
  const Eigen::Vector3d c = CircleOf(cloud);
  double h_lo = 1e300, h_hi = -1e300;
  for (const auto* set : {&cloud.reference, &cloud.moved}) {
    for (const Eigen::Vector3f& p : *set) {
      h_lo = std::min<double>(h_lo, p.y());
      h_hi = std::max<double>(h_hi, p.y());
    }
  }
  const double h_mid = 0.5 * (h_lo + h_hi);
  Append(cloud.reference, 1.f, points_per_pair, c, h_mid, rng, in);
  Append(cloud.moved, -1.f, points_per_pair, c, h_mid, rng, in);
  in.points = 2 * points_per_pair;
  return in;
}

StaggerCloud Augment(const StaggerSample& sample, const AugmentOptions& o, std::mt19937& rng,
                     Eigen::Vector2d& shift) {
  std::uniform_real_distribution<double> u01(0., 1.);
  StaggerCloud c = sample.cloud;
  for (Eigen::Vector3f& p : c.moved) {
    p.x() += static_cast<float>(sample.shift.x());
    p.z() += static_cast<float>(sample.shift.y());
  }
  const Eigen::Vector3d circle = CircleOf(c);  // the true section, both pairs aligned
  const double angle = 2. * std::numbers::pi * u01(rng);
  const double scale = o.min_scale + (o.max_scale - o.min_scale) * u01(rng);
  const double noise = o.max_noise_mm * u01(rng), keep = o.min_keep + (1. - o.min_keep) * u01(rng);
  Bump bump;
  if (u01(rng) < o.bulge_probability) {
    double h_lo = 1e300, h_hi = -1e300;
    for (const Eigen::Vector3f& p : c.reference) {
      h_lo = std::min<double>(h_lo, p.y());
      h_hi = std::max<double>(h_hi, p.y());
    }
    bump = {o.max_bulge_mm * (2. * u01(rng) - 1.), 2. * std::numbers::pi * u01(rng),
            h_lo + (h_hi - h_lo) * u01(rng), 20. + 40. * u01(rng)};
  }
  // Uniform in the radius (not the area): small shifts, the common case, as often as large.
  const double r_shift = o.max_shift_mm * u01(rng), t_shift = 2. * std::numbers::pi * u01(rng);
  shift = {r_shift * std::cos(t_shift), r_shift * std::sin(t_shift)};
  std::normal_distribution<double> gauss(0., 1.);
  const double ca = std::cos(angle), sa = std::sin(angle);
  auto transform = [&](std::vector<Eigen::Vector3f>& pts, bool moved) {
    std::vector<Eigen::Vector3f> out;
    for (const Eigen::Vector3f& p : pts) {
      if (u01(rng) > keep) continue;
      const double dx = p.x() - circle.x(), dz = p.z() - circle.y();
      const double rx = ca * dx - sa * dz, rz = sa * dx + ca * dz;
      const double r = std::hypot(rx, rz), t = std::atan2(rz, rx);
      const double r_new = scale * r + bump.At(t, scale * r, p.y()) + noise * gauss(rng);
      Eigen::Vector3f q(static_cast<float>(circle.x() + r_new * std::cos(t)), p.y(),
                        static_cast<float>(circle.y() + r_new * std::sin(t)));
      if (moved) {  // a pair that moved by s appears moved by -s; P_M = s puts it back
        q.x() -= static_cast<float>(shift.x());
        q.z() -= static_cast<float>(shift.y());
      }
      out.push_back(q);
    }
    pts = std::move(out);
  };
  transform(c.reference, false);
  transform(c.moved, true);
  return c;
}

StaggerResult EstimateStaggerLearned(const std::vector<Eigen::Vector3f>& pair_a,
                                     const std::vector<Eigen::Vector3f>& pair_b,
                                     const Eigen::Vector3d& base, const Eigen::Vector3d& up,
                                     const StaggerOptions& band, const StaggerNet& net,
                                     const LearnedStaggerOptions& how) {
  StaggerResult r;
  const StaggerCloud cloud = ToStaggerFrame(pair_a, pair_b, base, up, band);
  const std::size_t need = static_cast<std::size_t>(std::max(1, band.min_points_per_pair));
  if (cloud.reference.size() < need || cloud.moved.size() < need) {
    r.message = fmt::format("{} and {} points between {:g} and {:g} mm, at least {} each needed",
                            cloud.reference.size(), cloud.moved.size(), band.from_height_mm,
                            band.to_height_mm, need);
    return r;
  }
  r.solution.shift = PredictStaggerShift(cloud, net, how);  // a draw's start
  r.shift = StaggerFrameToWorld(r.solution.shift, up);
  r.ok = true;
  return r;
}

Eigen::Vector2d PredictStaggerShift(const StaggerCloud& cloud, const StaggerNet& net,
                                    const LearnedStaggerOptions& how) {
  std::mt19937 rng(20261218u);
  const int draws = std::max(1, how.draws);
  Eigen::Vector2d total = how.start.value_or(Eigen::Vector2d::Zero());
  for (int pass = 0; pass < std::max(1, how.iterations); ++pass) {
    std::vector<StaggerNetInput> batch;
    std::vector<Eigen::Matrix2d> back;
    for (int d = 0; d < draws; ++d) {
      const double t = 2. * std::numbers::pi * d / draws;
      const Eigen::Matrix2d rot = Eigen::Rotation2Dd(t).toRotationMatrix();
      batch.push_back(
          MakeNetInput(RotatedAndMoved(cloud, rot, total), net.config().points_per_pair, rng));
      back.push_back(rot.transpose());
    }
    const std::vector<Eigen::Vector2d> predicted = net.Predict(batch);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int d = 0; d < draws; ++d) mean += back[d] * predicted[d];
    total += mean / draws;
  }
  return total;
}

std::filesystem::path DefaultStaggerModel() {
  return std::filesystem::path(TUBESCOPE_MODELS_DIR) / "stagger-pointnet2.pt";
}

std::filesystem::path StaggerModelPath(const std::string& option) {
  return option.empty() ? DefaultStaggerModel() : std::filesystem::path(option);
}

}  // namespace tubescope
