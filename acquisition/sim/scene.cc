#include "acquisition/sim/scene.h"

#include <algorithm>
#include <cmath>

#include "core/record/board_layout.h"
#include "core/util/error.h"

namespace tubescope::sim {

void Specimen::Prepare() {
  cache_.e_z = e_x.cross(axis);
  cache_.bulge_c = std::cos(deformation.bulge_angle_rad);
  cache_.bulge_s = std::sin(deformation.bulge_angle_rad);
  cache_.oval_c = std::cos(deformation.ovalization_angle_rad);
  cache_.oval_s = std::sin(deformation.ovalization_angle_rad);
  cache_.ready = true;
}

double Specimen::Sway(double z) const {
  const double x = std::clamp(z / height_mm, 0., 1.);
  return deformation.sway_top_mm * x * x * (3. - x) * 0.5;
}

double Specimen::SwaySlope(double z) const {
  const double x = std::clamp(z / height_mm, 0., 1.);
  return deformation.sway_top_mm * (3. * x - 1.5 * x * x) / height_mm;
}

double Specimen::SwayCurvature(double z) const {
  const double x = std::clamp(z / height_mm, 0., 1.);
  return deformation.sway_top_mm * 3. * (1. - x) / (height_mm * height_mm);
}

Eigen::Vector3d Specimen::AxisPointAt(double z) const {
  return base_world + z * axis + Sway(z) * e_x;
}

Eigen::Vector3d Specimen::AxisPoint(double h) const {
  return AxisPointAt(h * (1. + deformation.axial_strain));
}

Eigen::Vector3d Specimen::SectionX(double h) const {
  if (!deformation.rotate_sections || deformation.sway_top_mm == 0.) return e_x;
  const double slope = SwaySlope(h * (1. + deformation.axial_strain));
  const double c = 1. / std::sqrt(1. + slope * slope);  // cos(atan(slope))
  return c * e_x - (slope * c) * axis;
}

double Specimen::WidthAlongX(double Y) const {
  // Each side's fibre (theta 0 and pi) where it crosses the plane: solve z(h) . a = Y for the
  // material height (a fixed point: the section's tilt moves it by r sin(phi) at most).
  auto side = [&](double c) {
    double h = Y / (1. + deformation.axial_strain);
    Eigen::Vector3d p = SurfacePoint(c > 0. ? 0. : M_PI, h);
    for (int i = 0; i < 20; ++i) {
      const double miss = (p - base_world).dot(axis) - Y;
      if (std::abs(miss) < 1e-10) break;
      h -= miss / (1. + deformation.axial_strain);
      p = SurfacePoint(c > 0. ? 0. : M_PI, h);
    }
    return (p - base_world).dot(e_x);
  };
  return side(1.) - side(-1.);
}

double Specimen::Radius(double c, double s, double h) const {
  const Deformation& d = deformation;
  double r = radius_mm * (1. + d.radial_strain);
  if (d.bulge_amplitude_mm != 0.) {
    const double dh = (h - d.bulge_height_mm) / d.bulge_sigma_mm;
    const double cos_rel = c * cache_.bulge_c + s * cache_.bulge_s;
    double profile = d.bulge_ring + (1. - d.bulge_ring) * cos_rel;
    if (d.bulge_ovality != 0.) profile *= 1. + d.bulge_ovality * (2. * cos_rel * cos_rel - 1.);
    r += d.bulge_amplitude_mm * std::exp(-0.5 * dh * dh) * profile;
  }
  if (d.ovalization_mm != 0.) {
    const double co = c * cache_.oval_c + s * cache_.oval_s;
    r += d.ovalization_mm * (2. * co * co - 1.);
  }
  return r;
}

double Specimen::Radius(double theta, double h) const {
  return Radius(std::cos(theta), std::sin(theta), h);
}

Eigen::Vector3d Specimen::SurfacePoint(double theta, double h) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return AxisPoint(h) + Radius(c, s, h) * (c * SectionX(h) + s * e_z());
}

double Specimen::Implicit(const Eigen::Vector3d& p, double* theta, double* h_out) const {
  TS_CHECK(cache_.ready, "Specimen::Prepare() was not called");
  const Eigen::Vector3d d = p - base_world;
  const double da = d.dot(axis), dx = d.dot(e_x), dz = d.dot(cache_.e_z);
  const double k = 1. + deformation.axial_strain;
  // The material section through p: its place z along a where p - c(z) lies in the section's
  // plane, m(z) = cos(phi) (da - z) + sin(phi) (dx - s(z)) = 0 with phi = atan s'(z); exact at
  // once without the rotation. With it: one step, enough (~0.01 mm) where p is more than
  // 0.05 mm off the surface (the ray marcher's long steps); nearer, a Newton step more (the
  // curvature included: quadratic, from ~0.01 to ~1e-10 mm). In the (a, e_x, e_z) components.
  double z = da, s = Sway(z), c = 1., sn = 0.;
  auto value = [&] {
    const double qx = c * (dx - s) - sn * (da - z), qz = dz;
    const double rho = std::sqrt(qx * qx + qz * qz);
    if (theta) *theta = std::atan2(qz, qx);
    if (h_out) *h_out = z / k;
    if (rho < 1e-9) return -radius_mm;
    return rho - Radius(qx / rho, qz / rho, z / k);
  };
  if (!deformation.rotate_sections || deformation.sway_top_mm == 0.) return value();
  const double inv_h = 1. / height_mm, a_top = deformation.sway_top_mm;
  // |slope| <= 0.05 here: cos(atan(slope)) and 1 / m' by their series (errors below 1e-11).
  double x = 0., slope = 0.;
  auto settle = [&] {  // the sway, slope and section axes at z
    x = std::clamp(z * inv_h, 0., 1.);
    s = a_top * x * x * (3. - x) * 0.5;
    slope = a_top * (3. * x - 1.5 * x * x) * inv_h;
    const double q = slope * slope;
    c = 1. - q * (0.5 - q * (0.375 - q * 0.3125));
    sn = slope * c;
  };
  auto step = [&](bool newton) {  // the change of z that zeroes m
    settle();
    const double m = c * (da - z) + sn * (dx - s);
    // m' = -1/c + e, e = s'' c^3 ((dx - s) - slope (da - z)); -1/m' = c (1 + c e + (c e)^2).
    const double ce =
        newton ? 3. * a_top * (1. - x) * inv_h * inv_h * c * c * c * c * ((dx - s) - slope * (da - z))
               : 0.;
    return m * c * (1. + ce * (1. + ce));
  };
  z += step(false);
  settle();
  const double rough = value();
  if (std::abs(rough) > 0.05) return rough;
  z += step(true);
  settle();
  return value();
}

double Specimen::MaxRadialDeviation() const {
  return std::abs(deformation.bulge_amplitude_mm) * (1. + std::abs(deformation.bulge_ovality)) +
         std::abs(deformation.ovalization_mm);
}

Specimen::RadialPeak Specimen::PeakRadialDeviation() const {
  RadialPeak best{-1e30, 0., 0.};
  auto visit = [&](double theta, double h) {
    const double d = Radius(theta, h) - radius_mm;
    if (d > best.deviation_mm) best = {d, h, theta};
  };
  for (double h = 0.; h <= height_mm; h += 1.) {
    for (int k = 0; k < 720; ++k) visit(k * M_PI / 360., h);
  }
  const RadialPeak coarse = best;
  for (double dh = -1.; dh <= 1.; dh += 0.05) {
    for (double dt = -M_PI / 360.; dt <= M_PI / 360.; dt += M_PI / 7200.) {
      visit(coarse.angle_rad + dt, std::clamp(coarse.height_mm + dh, 0., height_mm));
    }
  }
  best.angle_rad = std::fmod(best.angle_rad + 2. * M_PI, 2. * M_PI);
  return best;
}

std::optional<double> Specimen::Intersect(const Ray& ray, double t_max) const {
  // Bounding cylinder around the straight axis, wide enough for sway and bulge.
  const double bound = radius_mm + MaxRadialDeviation() + std::abs(deformation.sway_top_mm) + 1.;
  const Eigen::Vector3d oc = ray.origin - base_world;
  const Eigen::Vector3d d_perp = ray.dir - ray.dir.dot(axis) * axis;
  const Eigen::Vector3d o_perp = oc - oc.dot(axis) * axis;
  const double a = d_perp.squaredNorm();
  const double b = 2. * d_perp.dot(o_perp);
  const double c = o_perp.squaredNorm() - bound * bound;
  const double disc = b * b - 4. * a * c;
  if (a < 1e-12 || disc < 0.) return std::nullopt;
  const double sq = std::sqrt(disc);
  double t = std::max(0., (-b - sq) / (2. * a));
  const double t_exit = std::min(t_max, (-b + sq) / (2. * a));
  if (t >= t_exit) return std::nullopt;
  // Sphere tracing: |grad f| <= ~1.15 for the deformations we model, so f / 1.25 never
  // overshoots; then Newton steps polish the root to ~1e-9 mm.
  constexpr double kLipschitz = 1.25;
  auto g = [&](double tt) { return Implicit(ray.origin + tt * ray.dir); };
  for (int it = 0; it < 300 && t < t_exit; ++it) {
    const double f = g(t);
    if (f < 0.3) {
      // Newton polish (forward-difference derivative); accepted only while it converges,
      // otherwise sphere tracing goes on (grazing rays).
      double tn = t, fn = f;
      bool converged = std::abs(fn) < 1e-9;
      for (int n = 0; n < 8 && !converged; ++n) {
        const double eps = 1e-5;
        const double df = (g(tn + eps) - fn) / eps;
        if (df > -1e-3) break;
        const double next = tn - fn / df;
        if (std::abs(next - tn) > 1.0) break;
        tn = next;
        const double fnext = g(tn);
        if (std::abs(fnext) > std::abs(fn)) break;
        fn = fnext;
        converged = std::abs(fn) < 1e-9;
      }
      if (converged || f < 1e-6) {
        const double t_hit = converged ? tn : t;
        double hh = 0.;
        Implicit(ray.origin + t_hit * ray.dir, nullptr, &hh);
        if (hh < 0. || hh > height_mm || t_hit > t_max) return std::nullopt;
        return t_hit;
      }
    }
    t += std::max(f, 1e-7) / kLipschitz;
  }
  return std::nullopt;
}

std::vector<Eigen::Vector3d> Target::ObjectPoints() const { return BoardPoints(board); }

void Target::Extent(double* u0, double* v0, double* u1, double* v1) const {
  const double s = board.square_mm;
  if (board.type == BoardType::kChessboard) {
    // (cols + 1) x (rows + 1) squares, the first square's corner at (-s, -s).
    *u0 = -s - margin_squares * s;
    *v0 = -s - margin_squares * s;
    *u1 = board.cols * s + margin_squares * s;
    *v1 = board.rows * s + margin_squares * s;
  } else {
    BoardPointExtent(board, u0, v0, u1, v1);
    *u0 -= 2. * s * margin_squares;
    *v0 -= 2. * s * margin_squares;
    *u1 += 2. * s * margin_squares;
    *v1 += 2. * s * margin_squares;
  }
}

std::optional<double> Target::Intersect(const Ray& ray, double* u, double* v) const {
  const Eigen::Vector3d o = T_board_world * ray.origin;
  const Eigen::Vector3d d = T_board_world.linear() * ray.dir;
  if (std::abs(d.z()) < 1e-12) return std::nullopt;
  const double t = -o.z() / d.z();
  if (t <= 0.) return std::nullopt;
  const Eigen::Vector3d p = o + t * d;
  double u0, v0, u1, v1;
  Extent(&u0, &v0, &u1, &v1);
  if (p.x() < u0 || p.x() > u1 || p.y() < v0 || p.y() > v1) return std::nullopt;
  *u = p.x();
  *v = p.y();
  return t;
}

namespace {
// Band-limited square wave on [0, n]: +1/-1 alternating per unit interval starting with +1,
// blended over the footprint w (in units) at the inner edges 1 .. n-1 only.
double FilteredSquare(double x, int n, double w) {
  x = std::clamp(x, 0., static_cast<double>(n));
  const long long k =
      std::min(static_cast<long long>(std::floor(x)), static_cast<long long>(n - 1));
  const double f = x - static_cast<double>(k);
  const double sign = (k % 2 == 0) ? 1. : -1.;
  double edge = 1e9;
  if (k > 0) edge = std::min(edge, f);
  if (k < n - 1) edge = std::min(edge, 1. - f);
  return sign * std::clamp(edge / std::max(0.5 * w, 1e-9), 0., 1.);
}

double Coverage(double signed_inside, double w) {
  return std::clamp(0.5 + signed_inside / std::max(w, 1e-9), 0., 1.);
}
}  // namespace

double Target::Albedo(double u, double v, double w) const {
  constexpr double kWhite = 0.85, kBlack = 0.05;
  const double s = board.square_mm;
  if (board.type == BoardType::kChessboard) {
    // (cols + 1) x (rows + 1) squares spanning [-s, cols*s] x [-s, rows*s]; the top-left
    // square is black. Inner edges are band-limited by the footprint, and so is the
    // pattern's outer boundary against the white margin.
    const double inside = std::min({u + s, board.cols * s - u, v + s, board.rows * s - v});
    const double cover = Coverage(inside, w);
    if (cover <= 0.) return kWhite;
    const double a = FilteredSquare(u / s + 1., board.cols + 1, w / s) *
                     FilteredSquare(v / s + 1., board.rows + 1, w / s);
    const double black = 0.5 * (1. + a) * cover;
    return kWhite + (kBlack - kWhite) * black;
  }
  // Asymmetric circles: black discs on white, of the board's circle_diameter_mm (the rig.yaml the
  // simulator writes gives it: 0.6 s by default; OpenCV's gen_pattern.py uses 0.4 s).
  // dual_circles: the same grid twice, the first inverted (white discs on a black plate).
  const double r = 0.5 * SimDiscDiameterMm(board);
  auto disc_cover = [&](double uu) {
    const int i0 = static_cast<int>(std::floor(v / s));
    double cover = 0.;
    for (int i = i0 - 1; i <= i0 + 1; ++i) {
      if (i < 0 || i >= board.rows) continue;
      const double x0 = (i % 2) * s;
      const int j = static_cast<int>(std::lround((uu - x0) / (2. * s)));
      for (int jj = j - 1; jj <= j + 1; ++jj) {
        if (jj < 0 || jj >= board.cols) continue;
        const double d = std::hypot(uu - (2 * jj + i % 2) * s, v - i * s) - r;
        cover = std::max(cover, Coverage(-d, w));
      }
    }
    return cover;
  };
  if (board.type == BoardType::kDualCircles) {
    const double plate =
        Coverage(std::min({u + s, 2. * board.cols * s - u, v + s, board.rows * s - v}), w);
    const double black =
        plate > 0. ? plate * (1. - disc_cover(u)) : disc_cover(u - DualOffsetMm(board));
    return kWhite + (kBlack - kWhite) * black;
  }
  return kWhite + (kBlack - kWhite) * disc_cover(u);
}

void Scene::Prepare() {
  plate_x = (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(up) * up).normalized();
  plate_z = plate_x.cross(up);
  if (target) target->SetPose(target->T_world_board);
}

namespace {

// The nearest of the backdrop, the foundation plate's top, the floor and the plate's sides
// that `ray` hits before best.t.
void CastEnvironment(const Scene& scene, const Ray& ray, Hit& best) {
  const Environment& env = scene.environment;
  const Eigen::Vector3d& up = scene.up;
  const Eigen::Vector3d& base_point = scene.base_point;
  const double denom_backdrop = ray.dir.dot(env.backdrop_normal);
  if (denom_backdrop < -1e-9) {
    const double t = (env.backdrop_point - ray.origin).dot(env.backdrop_normal) / denom_backdrop;
    if (t > 0. && t < best.t) {
      best.t = t;
      best.object = Hit::Object::kBackdrop;
      best.normal = env.backdrop_normal;
    }
  }
  // Foundation plate top (plane through base_point, normal up) and floor below it.
  const Eigen::Vector3d floor_point = base_point - env.plate_thickness_mm * up;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d p0 = k == 0 ? base_point : floor_point;
    const double denom = ray.dir.dot(up);
    if (denom >= -1e-9) continue;
    const double t = (p0 - ray.origin).dot(up) / denom;
    if (t <= 0. || t >= best.t) continue;
    const Eigen::Vector3d p = ray.origin + t * ray.dir;
    const Eigen::Vector3d off = p - base_point;
    const Eigen::Vector3d lateral = off - off.dot(up) * up;
    const bool on_plate = lateral.cwiseAbs().maxCoeff() <= env.plate_half_size_mm;
    if (k == 0 && !on_plate) continue;
    best.t = t;
    best.object = k == 0 ? Hit::Object::kPlate : Hit::Object::kFloor;
    best.normal = up;
  }
  // Plate sides (vertical faces of the box), seen below the plate's top edge.
  const Eigen::Vector3d faces[4] = {scene.plate_x, -scene.plate_x, scene.plate_z, -scene.plate_z};
  for (const Eigen::Vector3d& n0 : faces) {
    const double denom = ray.dir.dot(n0);
    if (denom >= -1e-9) continue;
    const Eigen::Vector3d face = base_point + env.plate_half_size_mm * n0;
    const double t = (face - ray.origin).dot(n0) / denom;
    if (t <= 0. || t >= best.t) continue;
    const Eigen::Vector3d off = ray.origin + t * ray.dir - base_point;
    const double depth = -off.dot(up);
    const Eigen::Vector3d lateral = off - off.dot(up) * up - off.dot(n0) * n0;
    if (depth < 0. || depth > env.plate_thickness_mm || lateral.norm() > env.plate_half_size_mm) {
      continue;
    }
    best.t = t;
    best.object = Hit::Object::kPlate;
    best.normal = n0;
  }
}

// The specimen's surface when nearer than best.t: its angle and height there, the normal from
// forward differences of the implicit function (zero at the hit).
void CastSpecimen(const Specimen& specimen, const Ray& ray, Hit& best, double* theta, double* h) {
  const auto t = specimen.Intersect(ray, best.t);
  if (!t || *t >= best.t) return;
  best.t = *t;
  best.object = Hit::Object::kSpecimen;
  const Eigen::Vector3d p = ray.origin + *t * ray.dir;
  specimen.Implicit(p, theta, h);
  const double e = 0.01, f0 = specimen.Implicit(p);
  Eigen::Vector3d g;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
    dp[a] = e;
    g[a] = (specimen.Implicit(p + dp) - f0) / e;
  }
  best.normal = g.normalized();
}

// The hit's albedo from its object's texture, band-limited to the sample's footprint `w` (mm).
void SetAlbedo(const Scene& scene, Hit& best, double w, double theta, double h, double tu,
               double tv) {
  const Environment& env = scene.environment;
  switch (best.object) {
    case Hit::Object::kSpecimen: {
      double th = theta < 0. ? theta + 2. * M_PI : theta;
      const Specimen& sp = *scene.specimen;
      const double u = th * sp.radius_mm;
      best.albedo = sp.speckle.Albedo(u, h, w);
      const Deformation& d = sp.deformation;
      if (d.flaking > 0. && std::abs(h - d.bulge_height_mm) < 2. * d.bulge_sigma_mm) {
        SpeckleTexture under = sp.speckle;
        under.seed = Hash(sp.speckle.seed, 5);
        best.albedo = (1. - d.flaking) * best.albedo + d.flaking * under.Albedo(u, h, w);
      }
      break;
    }
    case Hit::Object::kTarget:
      best.albedo = scene.target->Albedo(tu, tv, w);
      break;
    case Hit::Object::kBackdrop: {
      best.albedo = env.backdrop.Albedo(best.point.x(), best.point.y(), w);
      break;
    }
    case Hit::Object::kPlate: {
      const Eigen::Vector3d off = best.point - scene.base_point;
      best.albedo = env.plate.Albedo(off.x() + off.y(), off.z() + 0.5 * off.y(), w);
      break;
    }
    case Hit::Object::kFloor:
      best.albedo = env.floor.Albedo(best.point.x(), best.point.z(), w);
      break;
    case Hit::Object::kNone:
      break;
  }
}

}  // namespace

Hit Scene::Cast(const Ray& ray, double spread) const {
  Hit best;
  best.t = 1e30;
  CastEnvironment(*this, ray, best);
  double tu = 0., tv = 0.;
  if (target) {
    double u = 0., v = 0.;
    if (auto t = target->Intersect(ray, &u, &v); t && *t < best.t) {
      best.t = *t;
      best.object = Hit::Object::kTarget;
      Eigen::Vector3d n = target->T_world_board.linear().col(2);
      best.normal = n.dot(ray.dir) < 0. ? n : Eigen::Vector3d(-n);
      tu = u;
      tv = v;
    }
  }
  double theta = 0., h = 0.;
  if (specimen) CastSpecimen(*specimen, ray, best, &theta, &h);
  if (best.object == Hit::Object::kNone) return best;
  best.point = ray.origin + best.t * ray.dir;
  const double cos_inc = std::max(0.25, std::abs(best.normal.dot(ray.dir)));
  SetAlbedo(*this, best, best.t * spread / cos_inc, theta, h, tu, tv);
  return best;
}

double Scene::Shade(const Hit& hit) const {
  if (hit.object == Hit::Object::kNone) return 0.;
  double e = ambient;
  for (const Light& l : lights) {
    const Eigen::Vector3d to = l.position - hit.point;
    const double d2 = to.squaredNorm();
    const double cosl = hit.normal.dot(to) / std::sqrt(d2);
    if (cosl > 0.) e += l.intensity * cosl * (1.0e6 / d2);
  }
  return hit.albedo * e;
}

}  // namespace tubescope::sim
