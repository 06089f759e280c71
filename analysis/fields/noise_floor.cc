#include "analysis/fields/noise_floor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include <nlohmann/json.hpp>

#include "analysis/tracking/surface_strain.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Per scope ("all", each pair, "overlap") whether each point of the reference grid is in it.
struct Scopes {
  std::vector<std::string> names;
  std::vector<std::vector<char>> member;
};

Scopes MakeScopes(const FrameField& f, const std::vector<std::string>& pair_ids) {
  const std::size_t n = f.points.size();
  Scopes s;
  s.names.push_back("all");
  s.member.emplace_back(n, 1);
  std::vector<std::array<double, 2>> range(pair_ids.size(), {360., 0.});
  for (const FieldPoint& p : f.points) {
    if (p.pair < 0 || p.pair >= static_cast<int>(pair_ids.size()) || !std::isfinite(p.x_ref))
      continue;
    auto& r = range[static_cast<std::size_t>(p.pair)];
    r = {std::min(r[0], p.angle_deg), std::max(r[1], p.angle_deg)};
  }
  for (std::size_t k = 0; k < pair_ids.size(); ++k) {
    s.names.push_back(pair_ids[k]);
    s.member.emplace_back(n, 0);
    for (std::size_t i = 0; i < n; ++i) s.member.back()[i] = f.points[i].pair == int(k);
  }
  // The overlap: a point whose reference angle lies in another pair's angular range.
  s.names.push_back("overlap");
  s.member.emplace_back(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const FieldPoint& p = f.points[i];
    for (std::size_t k = 0; k < range.size(); ++k) {
      if (int(k) != p.pair && p.angle_deg >= range[k][0] && p.angle_deg <= range[k][1])
        s.member.back()[i] = 1;
    }
  }
  return s;
}

// Squared deviations about each frame's mean, pooled: sqrt(sum / (values - frames)).
struct Pool {
  double ss = 0.;
  long values = 0, dof = 0;
  int frames = 0;
  void Add(const std::vector<double>& v) {
    if (v.size() < 2) return;
    double mean = 0.;
    for (double x : v) mean += x / static_cast<double>(v.size());
    for (double x : v) ss += (x - mean) * (x - mean);
    values += static_cast<long>(v.size());
    dof += static_cast<long>(v.size()) - 1;
    ++frames;
  }
  double Sd() const { return dof > 0 ? std::sqrt(ss / static_cast<double>(dof)) : kNaN; }
};

using Component = double FieldPoint::*;
constexpr std::array<Component, 3> kDisplacement = {
    &FieldPoint::u_radial_mm, &FieldPoint::u_tangential_mm, &FieldPoint::u_axial_mm};
constexpr std::array<Component, 3> kStrain = {&FieldPoint::e_hoop, &FieldPoint::e_axial,
                                              &FieldPoint::e_shear};

// One component's finite values among a scope's points.
std::vector<double> Values(const FrameField& f, const std::vector<char>& member, Component c) {
  std::vector<double> v;
  for (std::size_t i = 0; i < f.points.size() && i < member.size(); ++i) {
    const double x = f.points[i].*c;
    if (member[i] && std::isfinite(x)) v.push_back(x);
  }
  return v;
}

// The rows of one window (0: the stored strain) over every scope.
std::vector<NoiseFloorRow> Rows(const std::vector<const FrameField*>& frames, const Scopes& s,
                                double window_mm) {
  std::vector<std::array<Pool, 3>> disp(s.names.size()), strain(s.names.size());
  StrainOptions o;
  o.window_mm = window_mm;
  o.cubic_window_mm = 2.5 * window_mm;
  o.sigma_target = 0.;
  for (const FrameField* stored : frames) {
    const FrameField f = window_mm > 0. ? StrainsAt(*stored, o) : *stored;
    for (std::size_t k = 0; k < s.names.size(); ++k) {
      for (int c = 0; c < 3; ++c) {
        disp[k][c].Add(Values(f, s.member[k], kDisplacement[c]));
        strain[k][c].Add(Values(f, s.member[k], kStrain[c]));
      }
    }
  }
  std::vector<NoiseFloorRow> out;
  for (std::size_t k = 0; k < s.names.size(); ++k) {
    NoiseFloorRow r;
    r.scope = s.names[k];
    r.window_mm = window_mm;
    r.frames = disp[k][0].frames;
    r.samples = disp[k][0].values;
    r.strain_samples = strain[k][0].values;
    r.u_radial_mm = disp[k][0].Sd();
    r.u_tangential_mm = disp[k][1].Sd();
    r.u_axial_mm = disp[k][2].Sd();
    r.e_hoop = strain[k][0].Sd();
    r.e_axial = strain[k][1].Sd();
    r.e_shear = strain[k][2].Sd();
    out.push_back(r);
  }
  return out;
}

}  // namespace

FrameField StrainsAt(FrameField f, const StrainOptions& o) {
  const std::size_t n = f.points.size();
  std::vector<std::optional<Eigen::Vector3d>> ref(n), now(n);
  std::vector<int> group(n);
  for (std::size_t i = 0; i < n; ++i) {
    const FieldPoint& p = f.points[i];
    group[i] = p.pair;
    if (std::isfinite(p.x_ref)) ref[i] = Eigen::Vector3d(p.x_ref, p.y_ref, p.z_ref);
    if (p.followed()) now[i] = Eigen::Vector3d(p.x, p.y, p.z);
  }
  const std::vector<PointStrain> s =
      SurfaceStrains(ref, now, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), o, {}, group);
  for (std::size_t i = 0; i < n; ++i) {
    FieldPoint& p = f.points[i];
    p.e_hoop = s[i].ok ? s[i].e_hoop : kNaN;
    p.e_axial = s[i].ok ? s[i].e_axial : kNaN;
    p.e_shear = s[i].ok ? s[i].e_shear : kNaN;
  }
  return f;
}

NoiseFloor MeasureNoiseFloor(const std::vector<FrameField>& fields,
                             const std::vector<std::string>& pair_ids,
                             const std::vector<double>& windows_mm) {
  NoiseFloor out;
  std::vector<const FrameField*> frames;
  for (const FrameField& f : fields) {
    if (f.frame == f.reference_frame) continue;
    frames.push_back(&f);
    out.frames.push_back(f.frame);
  }
  if (frames.empty()) {
    throw Error(
        "noise floor: no frame besides the reference frame (its displacement is zero by "
        "construction); give stationary frames after it");
  }
  std::vector<double> windows;
  for (const FieldPoint& p : frames.front()->points)
    if (std::isfinite(p.strain_window_mm)) windows.push_back(p.strain_window_mm);
  if (!windows.empty()) {
    std::nth_element(windows.begin(), windows.begin() + windows.size() / 2, windows.end());
    out.stored_window_mm = windows[windows.size() / 2];
  } else {
    out.stored_window_mm = kNaN;
  }
  const Scopes scopes = MakeScopes(*frames.front(), pair_ids);
  out.rows = Rows(frames, scopes, 0.);
  for (double w : windows_mm) {
    if (!(w > 0.)) throw Error("noise floor: a strain window must be positive (mm)");
    for (NoiseFloorRow& r : Rows(frames, scopes, w)) out.rows.push_back(std::move(r));
  }
  return out;
}

namespace {

nlohmann::json Number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

nlohmann::json DisplacementJson(const NoiseFloorRow& r) {
  return {{"radial", Number(r.u_radial_mm)},
          {"tangential", Number(r.u_tangential_mm)},
          {"axial", Number(r.u_axial_mm)}};
}

nlohmann::json StrainJson(const NoiseFloorRow& r) {
  return {
      {"e_hoop", Number(r.e_hoop)}, {"e_axial", Number(r.e_axial)}, {"e_shear", Number(r.e_shear)}};
}

}  // namespace

std::string NoiseFloorJson(const NoiseFloor& n) {
  nlohmann::json j;
  j["frames"] = n.frames;
  j["window_mm"] = Number(n.stored_window_mm);
  for (const NoiseFloorRow& r : n.rows) {
    if (r.scope == "all" && r.window_mm == 0.) {
      j["displacement_std_mm"] = DisplacementJson(r);
      j["strain_std"] = StrainJson(r);
    }
    j["rows"].push_back(
        {{"scope", r.scope},
         {"window_mm", r.window_mm > 0. ? Number(r.window_mm) : Number(n.stored_window_mm)},
         {"stored_strain", r.window_mm == 0.},
         {"frames", r.frames},
         {"samples", r.samples},
         {"strain_samples", r.strain_samples},
         {"displacement_std_mm", DisplacementJson(r)},
         {"strain_std", StrainJson(r)}});
  }
  return j.dump(2) + "\n";
}

}  // namespace tubescope
