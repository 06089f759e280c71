#include "analysis/pipeline/frame_uncertainty.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <future>

#include "analysis/pipeline/internal/crossing_window.h"
#include "analysis/pipeline/measure_clouds.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

using internal::CrossingWindow;
using internal::InCrossingWindow;
using internal::Window;
using internal::WindowShape;
using Values = std::vector<std::optional<double>>;  // one per draw

// The draws of frame `clouds`: seeded by the options' seed and the frame's own points, so a
// rerun (or another machine) draws the same calibrations for it.
std::uint64_t FrameSeed(std::uint64_t seed, const PairClouds& clouds) {
  std::uint64_t h = 1469598103934665603ull ^ seed;
  auto mix = [&](const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  for (const auto& [id, pts] : clouds) {
    const std::size_t n = pts.size();
    mix(&n, sizeof n);
    if (n > 0) mix(pts[n / 2].data(), 3 * sizeof(float));
  }
  return h;
}

struct DrawValues {
  std::vector<Values> mesh, fit;  // per section
  std::map<std::string, Values> px, pz;
  Values radius;
};

// Every `stride`-th element of each entry (all of them with stride 1).
template <class Map>
Map EveryNth(const Map& in, int stride) {
  Map out;
  for (const auto& [id, values] : in) {
    auto& kept = out[id];
    for (std::size_t i = 0; i < values.size(); i += static_cast<std::size_t>(stride))
      kept.push_back(values[i]);
  }
  return out;
}

// The points the draws move: every uncertainty.draw_stride-th point of each pair's cloud, with
// their sigmas, and (stride > 1) the chain measured on them with the nominal calibration, from
// which the draws' changes are then taken.
struct DrawnPoints {
  PairClouds clouds;
  std::map<std::string, std::vector<float>> sigmas;
  std::optional<FrameResult> nominal;
};

// `value` of a draw measured on the drawn points, carried to the frame's own: its change from
// the drawn points' nominal value added to the frame's value (none where either is missing).
std::optional<double> Carried(std::optional<double> value, std::optional<double> nominal,
                              std::optional<double> frame) {
  if (!value || !nominal || !frame) return std::nullopt;
  return *frame + (*value - *nominal);
}

// One draw's measurements, carried to the frame's values when the draws ran on fewer points.
void AddDraw(const FrameResult& d, const FrameResult& out, const FrameResult* nominal,
             DrawValues& v) {
  const auto carry = [&](std::optional<double> value, std::optional<double> at_nominal,
                         std::optional<double> at_frame) {
    return nominal ? Carried(value, at_nominal, at_frame) : value;
  };
  const std::size_t n_sections = v.mesh.size();
  for (std::size_t s = 0; s < n_sections && s < d.corrected.sections.size(); ++s) {
    const Section* ns = nominal && s < nominal->corrected.sections.size()
                            ? &nominal->corrected.sections[s]
                            : nullptr;
    const Section& fs = out.corrected.sections[s];
    const Section& ds = d.corrected.sections[s];
    v.mesh[s].push_back(
        carry(ds.mesh_width_mm, ns ? ns->mesh_width_mm : std::nullopt, fs.mesh_width_mm));
    v.fit[s].push_back(
        carry(ds.fit_diameter_mm, ns ? ns->fit_diameter_mm : std::nullopt, fs.fit_diameter_mm));
  }
  for (const auto& [id, st] : d.stagger) {
    const auto shift = [&](const FrameResult* r, int k) -> std::optional<double> {
      if (!r) return std::nullopt;
      const auto it = r->stagger.find(id);
      if (it == r->stagger.end()) return std::nullopt;
      return it->second.shift[k];
    };
    const auto x = carry(st.shift.x(), shift(nominal, 0), shift(&out, 0));
    const auto z = carry(st.shift.z(), shift(nominal, 2), shift(&out, 2));
    if (!x || !z) continue;
    v.px[id].push_back(x);
    v.pz[id].push_back(z);
  }
  v.radius.push_back(
      carry(d.corrected.cylinder.radius_mm,
            nominal ? std::optional<double>(nominal->corrected.cylinder.radius_mm) : std::nullopt,
            out.corrected.cylinder.radius_mm));
}

DrawValues RunDraws(const FrameResult& out, const PairClouds& clouds, const Calibration& cal,
                    const Rig& rig, const PipelineOptions& o) {
  CalibrationSampler sampler(cal, rig);
  DrawValues v;
  const std::size_t n_sections = out.corrected.sections.size();
  v.mesh.resize(n_sections), v.fit.resize(n_sections);
  if (sampler.pairs().empty()) return v;
  const int stride = o.uncertainty.draw_stride;
  DrawnPoints points;
  if (stride > 1) {
    points.clouds = EveryNth(clouds, stride);
    points.sigmas = EveryNth(out.filtered_sigma, stride);
  }
  const PairClouds& drawn_clouds = stride > 1 ? points.clouds : clouds;
  const auto& sigmas = stride > 1 ? points.sigmas : out.filtered_sigma;
  sampler.SetClouds(drawn_clouds);
  PipelineOptions draw_options = o;
  draw_options.stagger.covariance = false;  // the draws' spread is what is wanted
  // Each draw moves the frame's points a little: its fits start at the frame's own solutions
  // (the stagger: one solve with the frame's inlier limit, not the rounds from the arcs'
  // centres; the learned estimate: one pass from the frame's shift instead of two from zero).
  FitStarts starts;
  const CylinderFit& c = out.corrected.cylinder;
  starts.cylinder = CylinderStart{c.axis, c.point, c.radius_mm};
  for (const auto& [id, st] : out.stagger) starts.stagger[id] = st.solution;
  // The applied method's spread only ("both" applies the geometric one).
  if (o.stagger_method == StaggerMode::kBoth) draw_options.stagger_method = StaggerMode::kGeometric;
  if (stride > 1) {
    // A stride-th of the points: a slice of the stagger fit needs as many fewer, and the
    // height field's cells grow to hold as many points as before.
    StaggerOptions& st = draw_options.stagger;
    st.min_points_per_pair = std::max(10, st.min_points_per_pair / stride);
    draw_options.height_field.cell_mm *= std::sqrt(static_cast<double>(stride));
    try {
      points.nominal.emplace();
      MeasureCorrected(drawn_clouds, out.reference_pair, rig, draw_options, *points.nominal, sigmas,
                       starts, out.rest_axis);
    } catch (const Error&) {
      return v;  // the fewer points cannot be measured: no draws
    }
  }
  // The draws in order (the same digits on every run), measured on two threads (a frame's
  // latency; the chain is single-threaded), collected in order.
  std::mt19937_64 rng(FrameSeed(o.uncertainty.seed, clouds));
  std::vector<CalibrationSampler::Drawn> drawn(static_cast<std::size_t>(o.uncertainty.samples));
  for (CalibrationSampler::Drawn& d : drawn) d = sampler.DrawCalibration(rng);
  std::vector<std::optional<FrameResult>> measured(drawn.size());
  auto measure = [&](std::size_t first, std::size_t step) {
    for (std::size_t k = first; k < drawn.size(); k += step) {
      PairClouds moved = sampler.Apply(drawn[k]);
      for (const auto& [id, pts] : drawn_clouds) {
        if (!moved.count(id)) moved[id] = pts;
      }
      FrameResult d;
      try {
        MeasureCorrected(moved, out.reference_pair, rig, draw_options, d, sigmas, starts,
                         out.rest_axis);
        measured[k] = std::move(d);
      } catch (const Error&) {
        // a draw the chain cannot measure adds no value (DrawRms needs 2)
      }
    }
  };
  auto other = std::async(std::launch::async, measure, 1, 2);
  measure(0, 2);
  other.get();
  const FrameResult* nominal = points.nominal ? &*points.nominal : nullptr;
  for (const std::optional<FrameResult>& m : measured) {
    if (m) AddDraw(*m, out, nominal, v);
  }
  return v;
}

// A raw match in the specimen frame with the variance of its radial position from matching
// alone (mm^2).
struct MatchPoint {
  Eigen::Vector3f q;
  float radial_variance;
};

// DIC's per-point disparity sigma moves the point along dP/dd = -(P - C) / d
// (MatchingSigmaAlong; P - C nearly parallel to the rectified ray); its radial part is what a
// diameter sees.
std::vector<MatchPoint> MatchPoints(const FrameResult& out,
                                    const std::map<std::string, PairCloud>& raw,
                                    const Calibration& cal) {
  std::vector<MatchPoint> m;
  const Eigen::Isometry3d& T = out.corrected.frame.T_specimen_world;
  for (const auto& [id, cloud] : raw) {
    if (cloud.sigma_px.size() != cloud.points.size() ||
        cloud.disparity_px.size() != cloud.points.size()) {
      continue;
    }
    const PairCalibration* pc = cal.Pair(id);
    const CameraCalibration* left = pc ? cal.Camera(pc->left) : nullptr;
    if (!left) continue;
    const Eigen::Vector3d centre = left->T_world_cam.translation();
    const auto st = out.stagger.find(id);
    const Eigen::Vector3d shift =
        st == out.stagger.end() ? Eigen::Vector3d::Zero() : st->second.shift;
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      const Eigen::Vector3d p = cloud.points[i].cast<double>();
      const Eigen::Vector3d q = T * (p + shift);
      // The radial direction in the specimen frame (axis Y), carried back to the world.
      const Eigen::Vector3d radial =
          T.linear().transpose() * Eigen::Vector3d(q.x(), 0., q.z()).normalized();
      const double s =
          MatchingSigmaAlong(p, centre, cloud.disparity_px[i], cloud.sigma_px[i], radial);
      m.push_back({q.cast<float>(), static_cast<float>(s * s)});
    }
  }
  return m;
}

// Mean and count of the matching variance of the points a predicate takes.
template <class Pred>
std::pair<double, std::size_t> MatchingVariance(const std::vector<MatchPoint>& m, Pred take) {
  double sum = 0.;
  std::size_t n = 0;
  for (const MatchPoint& p : m) {
    if (!take(p.q)) continue;
    sum += p.radial_variance;
    ++n;
  }
  return {n ? sum / static_cast<double>(n) : 0., n};
}

// Each pair's shift covariance in the specimen frame's (X, Z).
std::map<std::string, Eigen::Matrix2d> ShiftCovariances(const FrameResult& out, const Rig& rig) {
  const Eigen::Vector3d up = rig.specimen.up_world.normalized();
  const Eigen::Vector3d ex =
      (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(up) * up).normalized();
  const Eigen::Vector3d ez = ex.cross(up);
  const Eigen::Matrix3d R = out.corrected.frame.T_specimen_world.linear();
  Eigen::Matrix2d A;
  A << (R * ex).x(), (R * ez).x(), (R * ex).z(), (R * ez).z();
  std::map<std::string, Eigen::Matrix2d> c;
  for (const auto& [id, s] : out.stagger) c[id] = A * s.fit_covariance * A.transpose();
  return c;
}

// The fit diameter's response to each pair's shift (linearized circle fit over the slab):
// dR / d(shift) = row 2 of N^-1 sum_i (n_i, 1) n_i^T over the pair's points.
double FitStaggerVariance(const std::vector<Eigen::Vector3f>& pts,
                          const std::vector<const std::string*>& pair_of, double h, double slab,
                          const std::map<std::string, Eigen::Matrix2d>& shift_cov) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  std::map<std::string, Eigen::Matrix<double, 3, 2>> moved;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (std::abs(pts[i].y() - h) > 0.5 * slab) continue;
    const Eigen::Vector2d n = Eigen::Vector2d(pts[i].x(), pts[i].z()).normalized();
    const Eigen::Vector3d row(n.x(), n.y(), 1.);
    normal += row * row.transpose();
    const auto c = shift_cov.find(*pair_of[i]);
    if (c == shift_cov.end()) continue;
    auto& m = moved.try_emplace(c->first, Eigen::Matrix<double, 3, 2>::Zero()).first->second;
    m += row * n.transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(normal);
  if (!lu.isInvertible()) return 0.;
  double var = 0.;
  for (const auto& [id, m] : moved) {
    const Eigen::RowVector2d g = (lu.inverse() * m).row(2);
    var += 4. * (g * shift_cov.at(id) * g.transpose())(0, 0);  // diameter = 2 R
  }
  return var;
}

double Root(double variance) { return std::sqrt(std::max(0., variance)); }

}  // namespace

namespace {

// What every section's budget needs: the merged points (specimen frame) and which pair each
// came from, the raw matches' variances, how correlated neighbouring DIC points are, each
// pair's shift covariance and the height field's window.
struct BudgetInputs {
  const std::vector<Eigen::Vector3f>& points;
  std::vector<const std::string*> pair_of;
  std::vector<MatchPoint> matches;
  double correlated = 1.;
  std::map<std::string, Eigen::Matrix2d> shift_cov;
  WindowShape shape;
};

// The mesh width's budget at a section: its calibration part from the draws, the window
// scatter split into matching and fit parts (both crossings), the stagger part from the pairs'
// shares of each crossing's window.
SigmaBudget MeshSigma(const BudgetInputs& in, Section& sec, const Values& draws) {
  const double h = sec.height_mm;
  SigmaBudget b;
  b.calibration_mm = DrawRms(*sec.mesh_width_mm, draws).value_or(0.);
  double noise = 0., matching = 0., stagger = 0.;
  std::map<std::string, double> fraction_difference;
  Window windows[2];
  for (int k = 0; k < 2; ++k) {
    const int side = k == 0 ? 1 : -1;
    const Window& w = windows[k] = CrossingWindow(in.points, in.pair_of, h, side, in.shape);
    WindowShape used = in.shape;
    used.half_arc *= w.widened;
    if (w.factor > 0.) noise += in.correlated * w.scatter_variance * w.factor;
    const auto [mv, mn] = MatchingVariance(
        in.matches, [&](const Eigen::Vector3f& q) { return InCrossingWindow(q, h, side, used); });
    // The matches' mean variance over their own count, inflated as the model's value is.
    if (mn > 0 && w.factor > 0.)
      matching +=
          in.correlated * mv * w.factor * static_cast<double>(w.n) / static_cast<double>(mn);
    for (const auto& [id, f] : w.fraction) fraction_difference[id] += side * f;
  }
  sec.mesh_flag = internal::CrossingFlag(windows[0], windows[1], in.shape);
  for (const auto& [id, c] : in.shift_cov) {
    const double f = fraction_difference.count(id) ? fraction_difference[id] : 0.;
    stagger += f * f * c(0, 0);  // the width is along X
  }
  b.matching_mm = Root(matching);
  b.fit_mm = Root(noise - matching);
  b.stagger_mm = Root(stagger);
  return b;
}

// The circle fit diameter's budget at a section: calibration from the draws, the fit's own
// variance split into matching and fit parts, the stagger part through the linearized fit.
SigmaBudget FitSigma(const BudgetInputs& in, const Section& sec, const Values& draws,
                     double slab_mm) {
  const double h = sec.height_mm;
  SigmaBudget b;
  b.calibration_mm = DrawRms(*sec.fit_diameter_mm, draws).value_or(0.);
  const double noise = in.correlated * 4. * sec.fit_rms_mm * sec.fit_rms_mm * sec.fit_radius_factor;
  const auto [mv, mn] = MatchingVariance(
      in.matches, [&](const Eigen::Vector3f& q) { return std::abs(q.y() - h) <= 0.5 * slab_mm; });
  const double matching = mn > 0 ? in.correlated * 4. * mv * sec.fit_radius_factor : 0.;
  b.matching_mm = Root(matching);
  b.fit_mm = Root(noise - matching);
  b.stagger_mm = Root(FitStaggerVariance(in.points, in.pair_of, h, slab_mm, in.shift_cov));
  return b;
}

// Neighbouring DIC points share pixels (subsets of 2r + 1 px every `step` px): their errors
// are correlated, and the mean of n of them varies as that of n step^2 / (2r + 1)^2
// independent ones. SGBM's points (no grid) are taken as independent.
double CorrelationFactor(const std::map<std::string, PairCloud>& raw, int subset_radius) {
  double correlated = 1.;
  for (const auto& [id, c] : raw) {
    if (c.grid_step_px <= 0) continue;
    const double side = 2. * subset_radius + 1.;
    correlated = std::max(correlated, side * side / (c.grid_step_px * c.grid_step_px));
  }
  return correlated;
}

// Each shift's sigma along world x and z: the draws' part and the fit's together.
void ShiftSigmas(const DrawValues& draws, FrameResult& out) {
  for (const auto& [id, st] : out.stagger) {
    const auto px = draws.px.find(id), pz = draws.pz.find(id);
    if (px == draws.px.end() || pz == draws.pz.end()) continue;
    const double cx = DrawRms(st.shift.x(), px->second).value_or(0.);
    const double cz = DrawRms(st.shift.z(), pz->second).value_or(0.);
    out.stagger_sigma[id] = Eigen::Vector2d(std::sqrt(cx * cx + st.fit_covariance(0, 0)),
                                            std::sqrt(cz * cz + st.fit_covariance(1, 1)));
  }
}

}  // namespace

void EstimateUncertainty(FrameResult& out, const PairClouds& clouds,
                         const std::map<std::string, PairCloud>& raw, const Calibration& cal,
                         const Rig& rig, const PipelineOptions& o) {
  if (o.uncertainty.samples <= 0) return;
  const DrawValues draws = RunDraws(out, clouds, cal, rig, o);
  MethodResult& m = out.corrected;
  if (draws.radius.size() < 2) return;  // no covariance, or the draws failed
  m.radius_sigma_mm = DrawRms(m.cylinder.radius_mm, draws.radius);
  BudgetInputs in{m.points};
  // Which pair each merged point came from (MeasureCorrected's order).
  in.pair_of.reserve(m.points.size());
  auto label = [&](const std::string& id) {
    in.pair_of.insert(in.pair_of.end(), clouds.at(id).size(), &id);
  };
  label(out.reference_pair);
  for (const StereoPair& p : rig.pairs) {
    if (p.id != out.reference_pair) label(p.id);
  }
  if (in.pair_of.size() != m.points.size()) return;  // not MeasureCorrected's cloud
  in.matches = MatchPoints(out, raw, cal);
  in.correlated = CorrelationFactor(raw, o.stereo.dic.subset_radius);
  in.shift_cov = ShiftCovariances(out, rig);
  const HeightFieldOptions& hf = o.height_field;
  const bool quadratic = hf.keep_height_curvature && hf.smooth_cells > 0;
  in.shape = WindowShape{((quadratic ? 2 : 1) * hf.smooth_cells + 0.5) * hf.cell_mm,
                         (hf.smooth_cells + 0.5) * hf.cell_mm, m.cylinder.radius_mm, quadratic};
  for (std::size_t s = 0; s < m.sections.size(); ++s) {
    Section& sec = m.sections[s];
    // A section measured in a frame of its own: its windows in that frame.
    std::vector<Eigen::Vector3f> moved;
    std::optional<BudgetInputs> own;
    if (sec.from_specimen) {
      moved.resize(m.points.size());
      for (std::size_t i = 0; i < moved.size(); ++i) moved[i] = *sec.from_specimen * m.points[i];
      own.emplace(
          BudgetInputs{moved, in.pair_of, in.matches, in.correlated, in.shift_cov, in.shape});
      for (MatchPoint& p : own->matches) p.q = *sec.from_specimen * p.q;
    }
    const BudgetInputs& at = own ? *own : in;
    if (sec.mesh_width_mm) sec.mesh_sigma = MeshSigma(at, sec, draws.mesh[s]);
    if (sec.fit_diameter_mm && std::isfinite(sec.fit_radius_factor)) {
      sec.fit_sigma = FitSigma(at, sec, draws.fit[s], o.section.slab_mm);
    }
  }
  ShiftSigmas(draws, out);
}

}  // namespace tubescope
