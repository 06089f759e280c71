#include "tests/bench/shape_from_tracks.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "analysis/cloud/cloud_io.h"
#include "analysis/fields/field_tracker.h"
#include "analysis/pipeline/measure_clouds.h"
#include "analysis/processing/field_processing.h"
#include "analysis/processing/record_processing.h"
#include "analysis/results/field_store.h"
#include "analysis/results/result_store.h"
#include "core/database/run_store.h"

namespace tubescope::bench {
namespace {

// Each pair's followed points: the reference place and the displacement to `field`'s frame
// (world, each frame's stagger shift taken off).
struct PairMotion {
  std::vector<Eigen::Vector3d> at_reference, displacement;
};
std::map<std::string, PairMotion> Motions(const FrameField& field, const FieldReference& ref,
                                          const Rig& rig, const std::vector<Stagger>& now,
                                          const std::vector<Stagger>& at_reference) {
  auto shifts = [](const std::vector<Stagger>& st) {
    std::map<std::string, Eigen::Vector3d> m;
    for (const Stagger& s : st) m[s.pair] = {s.px_mm, 0., s.pz_mm};
    return m;
  };
  const auto shift_now = shifts(now), shift_ref = shifts(at_reference);
  const Eigen::Isometry3d to_world = ref.specimen.T_specimen_world.inverse();
  std::map<std::string, PairMotion> out;
  for (const FieldPoint& p : field.points) {
    if (!p.followed() || p.pair < 0 || p.pair >= static_cast<int>(rig.pairs.size())) continue;
    const std::string& id = rig.pairs[static_cast<std::size_t>(p.pair)].id;
    Eigen::Vector3d w = to_world * Eigen::Vector3d(p.x, p.y, p.z);
    Eigen::Vector3d w0 = to_world * Eigen::Vector3d(p.x_ref, p.y_ref, p.z_ref);
    if (const auto it = shift_now.find(id); it != shift_now.end()) w -= it->second;
    if (const auto it = shift_ref.find(id); it != shift_ref.end()) w0 -= it->second;
    out[id].at_reference.push_back(w0);
    out[id].displacement.push_back(w - w0);
  }
  return out;
}

// A pair's rigid motion fitted to its points' displacements (least squares, small rotation):
// u(p) = t + w x (p - centre).
struct RigidMotion {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::Zero(),
                  w = Eigen::Vector3d::Zero();
  Eigen::Vector3d At(const Eigen::Vector3d& p) const { return t + w.cross(p - centre); }
};
RigidMotion FitRigid(const PairMotion& m) {
  RigidMotion r;
  for (const auto& p : m.at_reference) r.centre += p;
  r.centre /= static_cast<double>(m.at_reference.size());
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
  for (std::size_t i = 0; i < m.at_reference.size(); ++i) {
    const Eigen::Vector3d d = m.at_reference[i] - r.centre;
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>().setIdentity();
    J.rightCols<3>() << 0., d.z(), -d.y(), -d.z(), 0., d.x(), d.y(), -d.x(), 0.;  // w x d
    A += J.transpose() * J;
    b += J.transpose() * m.displacement[i];
  }
  const Eigen::Matrix<double, 6, 1> x = A.ldlt().solve(b);
  r.t = x.head<3>(), r.w = x.tail<3>();
  return r;
}

// The radial, tangential and axial unit directions (world) at world point p of the reference
// cylinder.
Eigen::Matrix3d CylinderBasis(const FieldReference& ref, const Eigen::Vector3d& p) {
  const Eigen::Vector3d a = ref.cylinder.axis.normalized();
  Eigen::Vector3d n = p - ref.cylinder.point;
  n = (n - n.dot(a) * a).normalized();
  Eigen::Matrix3d B;
  B.col(0) = n, B.col(1) = a.cross(n), B.col(2) = a;
  return B;
}

// The reference frame's stereo cloud of each pair moved by the tracked displacement: the pair's
// rigid motion, plus the rest interpolated (inverse-distance mean of the k nearest followed
// points) in radial / tangential / axial components, so an arc's far ends beyond the followed
// points move as the surface does (a uniform expansion stays radial).
PairClouds MovedClouds(const PairClouds& reference, const std::map<std::string, PairMotion>& motion,
                       const FieldReference& ref, int k) {
  PairClouds out;
  for (const auto& [id, cloud] : reference) {
    const auto it = motion.find(id);
    if (it == motion.end() || it->second.at_reference.size() < static_cast<std::size_t>(k))
      continue;
    const PairMotion& m = it->second;
    const RigidMotion rigid = FitRigid(m);
    std::vector<Eigen::Vector3d> rest(m.at_reference.size());
    for (std::size_t i = 0; i < rest.size(); ++i) {
      rest[i] = CylinderBasis(ref, m.at_reference[i]).transpose() *
                (m.displacement[i] - rigid.At(m.at_reference[i]));
    }
    std::vector<std::pair<double, int>> d(m.at_reference.size());
    for (const Eigen::Vector3f& c : cloud) {
      const Eigen::Vector3d q = c.cast<double>();
      for (std::size_t i = 0; i < d.size(); ++i)
        d[i] = {(m.at_reference[i] - q).squaredNorm(), static_cast<int>(i)};
      std::partial_sort(d.begin(), d.begin() + k, d.end());
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      double wsum = 0.;
      for (int j = 0; j < k; ++j) {
        const double w = 1. / (std::sqrt(d[j].first) + 0.5);
        u += w * rest[static_cast<std::size_t>(d[j].second)];
        wsum += w;
      }
      const Eigen::Vector3d moved = q + rigid.At(q) + CylinderBasis(ref, q) * (u / wsum);
      out[id].push_back(moved.cast<float>());
    }
  }
  return out;
}

struct Pooled {
  double sum = 0.;
  int n = 0;
  void Add(double e) { sum += std::abs(e), ++n; }
  double Mae() const { return n ? sum / n : NAN; }
};

// The truth's diameter at (timestamp, height); NaN when not listed.
double TrueDiameter(const std::vector<LaserReading>& truth, double t, double h) {
  for (const LaserReading& r : truth) {
    if (std::abs(r.timestamp_s - t) < 1e-3 && std::abs(r.height_mm - h) < 1e-6)
      return r.diameter_mm;
  }
  return NAN;
}

// The stored (stereo) corrected diameter of `frame` at height h by `estimator`; NaN when none.
double StereoDiameter(const std::vector<Measurement>& ms, int frame, double h, Estimator e) {
  for (const Measurement& m : ms) {
    if (m.frame == frame && m.method == Method::kCorrected && m.estimator == e &&
        std::abs(m.height_mm - h) < 1e-6)
      return m.diameter_mm;
  }
  return NAN;
}

// One frame's shape from `clouds` against the truth and the stored stereo shape: prints the
// row and adds to the pooled errors.
struct ShapeErrors {
  Pooled shift_t, shift_s, mesh_t, mesh_s, fit_t, fit_s;
};
void CompareFrame(const PairClouds& clouds, int frame, const std::optional<Eigen::Vector3d>& rest,
                  const Rig& rig, const PipelineOptions& o, const sim::SimRig& sim, double stamp,
                  const std::vector<LaserReading>& truth, const std::vector<Measurement>& ms,
                  const std::vector<Stagger>& stagger, ShapeErrors& e) {
  const auto size = [&](std::size_t p) {
    const auto it = clouds.find(rig.pairs[p].id);
    return it == clouds.end() ? std::size_t{0} : it->second.size();
  };
  std::printf("%5d %5zu/%-5zu |", frame, size(0), size(1));
  FrameResult out;
  try {
    MeasureCorrected(clouds, rig.pairs[0].id, rig, o, out, {}, {}, rest);
  } catch (const std::exception& ex) {
    std::printf(" failed: %s\n", ex.what());
    return;
  }
  const Eigen::Vector3d t = sim.ShiftAt(frame, rig.cameras[rig.pairs[1].left].id);
  const auto st = out.stagger.find(rig.pairs[1].id);
  const double et = st == out.stagger.end()
                        ? NAN
                        : std::hypot(st->second.shift.x() - t.x(), st->second.shift.z() - t.z());
  const double es = stagger.empty()
                        ? NAN
                        : std::hypot(stagger.front().px_mm - t.x(), stagger.front().pz_mm - t.z());
  e.shift_t.Add(et), e.shift_s.Add(es);
  std::printf(" %6.3f / %6.3f |", et, es);
  for (const Section& s : out.corrected.sections) {
    const double d = TrueDiameter(truth, stamp, s.height_mm);
    const double mt = s.mesh_width_mm.value_or(NAN) - d, ft = s.fit_diameter_mm.value_or(NAN) - d;
    const double msv = StereoDiameter(ms, frame, s.height_mm, Estimator::kMesh) - d;
    const double fsv = StereoDiameter(ms, frame, s.height_mm, Estimator::kFit) - d;
    if (std::isfinite(mt)) e.mesh_t.Add(mt);
    if (std::isfinite(msv)) e.mesh_s.Add(msv);
    if (std::isfinite(ft)) e.fit_t.Add(ft);
    if (std::isfinite(fsv)) e.fit_s.Add(fsv);
    std::printf(" %gmm %+.3f/%+.3f %+.3f/%+.3f", s.height_mm, mt, msv, ft, fsv);
  }
  std::printf("\n");
}

}  // namespace

void PrintShapeFromTracks(const TestRecord& record, Database& db, const sim::SimRig& sim,
                          const std::filesystem::path& truth_dir, const PipelineOptions& o,
                          int neighbours) {
  const Rig& rig = record.rig();
  const std::vector<FieldFrameRow> rows = FieldStore(db).Frames();
  if (rows.empty() || rig.pairs.size() < 2) return;
  const int ref_frame = ReadFieldFile(record.ResultPath(rows.front().path)).reference_frame;
  std::optional<FieldReference> ref;
  for (const CylinderRow& c : ResultStore(db).Cylinders(ref_frame)) {
    if (c.method == Method::kCorrected) ref = MakeFieldReference(ref_frame, c, rig);
  }
  if (!ref) return;
  PairClouds reference;
  for (const StereoPair& p : rig.pairs)
    reference[p.id] = ReadCloudFile(record.ResultPath(PairCloudPath(ref_frame, p.id))).points;
  const auto truth = ReadDiameterCsv(truth_dir / "diameters.csv");
  const auto ms = ResultStore(db).Measurements();
  std::map<int, double> stamp;
  for (const FrameRow& f : RunStore(db).Frames()) stamp[f.frame] = f.timestamp_s;
  std::optional<Eigen::Vector3d> rest;
  if (o.section_axis == SectionAxis::kRest) rest = ref->cylinder.axis;
  const std::vector<Stagger> stagger_ref = ResultStore(db).FrameStagger(ref_frame);
  std::printf(
      "\n== shape from the reference's stereo cloud moved by the tracks (T) against each "
      "frame's stereo cloud (S), errors mm ==\n");
  std::printf("%5s %11s | %-15s | %s\n", "frame", "points A/B", "shift T / S",
              "per section: mesh T / S, fit T / S");
  ShapeErrors e;
  for (const FieldFrameRow& row : rows) {
    const FrameField f = ReadFieldFile(record.ResultPath(row.path));
    const std::vector<Stagger> stagger = ResultStore(db).FrameStagger(f.frame);
    const PairClouds moved =
        MovedClouds(reference, Motions(f, *ref, rig, stagger, stagger_ref), *ref, neighbours);
    CompareFrame(moved, f.frame, f.frame == ref_frame ? std::nullopt : rest, rig, o, sim,
                 stamp[f.frame], truth, ms, stagger, e);
  }
  std::printf("MAE: shift T %.3f S %.3f | mesh T %.3f S %.3f | fit T %.3f S %.3f (mm)\n",
              e.shift_t.Mae(), e.shift_s.Mae(), e.mesh_t.Mae(), e.mesh_s.Mae(), e.fit_t.Mae(),
              e.fit_s.Mae());
}

}  // namespace tubescope::bench
