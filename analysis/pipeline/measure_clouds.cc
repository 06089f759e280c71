#include "analysis/pipeline/measure_clouds.h"

#include <chrono>

#include <fmt/core.h>

#include "analysis/stagger/learned_stagger.h"
#include "analysis/stagger/stagger_net.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Stage 4 for one pair: the estimates the options ask for; returns the one applied.
StaggerResult EstimatePairStagger(const std::vector<Eigen::Vector3f>& reference,
                                  const std::vector<Eigen::Vector3f>& pts, const std::string& pair,
                                  const std::string& ref, const Rig& rig, const PipelineOptions& o,
                                  const StaggerSigmas& sigmas, const FitStarts& starts,
                                  FrameResult& out) {
  const Eigen::Vector3d& base = rig.specimen.base_point_world;
  const Eigen::Vector3d& up = rig.specimen.up_world;
  auto check = [&](const StaggerResult& s, const char* method) {
    if (!s.ok) {
      throw Error(fmt::format("stagger correction ({}) of pair {} onto pair {}: {}", method, pair,
                              ref, s.message));
    }
  };
  StaggerResult geometric, learned;
  const auto start = starts.stagger.find(pair);
  const bool warm = start != starts.stagger.end();
  if (o.stagger_method != StaggerMode::kLearned) {
    const auto t = Clock::now();
    geometric = EstimateStagger(reference, pts, base, up, o.stagger, sigmas,
                                warm ? std::optional<StaggerStart>(start->second) : std::nullopt);
    check(geometric, "geometric");
    out.stagger_estimates.push_back({pair, StaggerMethod::kGeometric, geometric.shift, Since(t)});
  }
  if (o.stagger_method != StaggerMode::kGeometric) {
    const auto t = Clock::now();
    const auto net = StaggerNet::Shared(StaggerModelPath(o.stagger_model));
    LearnedStaggerOptions how;
    if (warm) {
      how.iterations = 1;  // a calibration draw: one pass from the frame's own estimate
      how.start = start->second.shift;
    }
    learned = EstimateStaggerLearned(reference, pts, base, up, o.stagger, *net, how);
    check(learned, "learned");
    out.stagger_estimates.push_back({pair, StaggerMethod::kLearned, learned.shift, Since(t)});
  }
  return o.stagger_method == StaggerMode::kLearned ? learned : geometric;
}

// Section h measured in its frame (SectionFromSpecimen): the points and the mesh moved into
// it, then both estimators as in the specimen frame.
Section MeasureRestSection(const MethodResult& m, const Eigen::Vector3d& rest_axis, double h,
                           const Rig& rig, const PipelineOptions& o, bool mesh,
                           std::span<const float> sigma) {
  const Eigen::Isometry3f T = SectionFromSpecimen(m, rest_axis, h, rig);
  std::vector<Eigen::Vector3f> points(m.points.size());
  for (std::size_t i = 0; i < points.size(); ++i) points[i] = T * m.points[i];
  Section section;
  if (mesh && m.mesh.ok) {
    TriangleMesh moved;
    moved.faces = m.mesh.mesh.faces;
    moved.vertices.resize(m.mesh.mesh.vertices.size());
    for (std::size_t i = 0; i < moved.vertices.size(); ++i) {
      moved.vertices[i] = T * m.mesh.mesh.vertices[i];
    }
    section = MeasureSection(points, moved, h, o.section, sigma);
  } else {
    section = MeasureSection(points, h, o.section, sigma);
  }
  section.from_specimen = T;
  return section;
}

}  // namespace

void MeasureMethod(MethodResult& m, const std::vector<Eigen::Vector3f>& merged, const Rig& rig,
                   const PipelineOptions& o, bool mesh, const std::string& label,
                   std::vector<StageTiming>& timings, std::span<const float> sigma,
                   const std::optional<CylinderStart>& start,
                   const std::optional<Eigen::Vector3d>& rest_axis) {
  auto t = Clock::now();
  m.cylinder = FitCylinder(merged, o.cylinder, sigma, {start, rig.specimen.up_world});
  if (!m.cylinder.ok) {
    throw Error(fmt::format("{} cylinder fit did not converge: {}", label, m.cylinder.message));
  }
  m.frame = MakeSpecimenFrame(m.cylinder, rig.specimen, rig.lasers);
  m.points.resize(merged.size());
  const Eigen::Isometry3f T = m.frame.T_specimen_world.cast<float>();
  for (std::size_t i = 0; i < merged.size(); ++i) m.points[i] = T * merged[i];
  timings.push_back({"cylinder_" + label, Since(t)});
  if (mesh) {
    t = Clock::now();
    // In the specimen frame the axis is Y through the origin (the fitted cylinder).
    m.mesh =
        o.mesher == Mesher::kPoisson
            ? BuildSurfaceMesh(m.points, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), o.mesh)
            : BuildHeightFieldMesh(m.points, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(),
                                   o.height_field);
    if (m.mesh.ok) {
      SetRadialDeviation(m.mesh.mesh, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(),
                         m.cylinder.radius_mm);
    }
    timings.push_back({"mesh_" + label, Since(t)});
  }
  t = Clock::now();
  for (double h : rig.specimen.sections_mm) {
    m.sections.push_back(rest_axis ? MeasureRestSection(m, *rest_axis, h, rig, o, mesh, sigma)
                         : mesh && m.mesh.ok
                             ? MeasureSection(m.points, m.mesh.mesh, h, o.section, sigma)
                             : MeasureSection(m.points, h, o.section, sigma));
  }
  timings.push_back({"sections_" + label, Since(t)});
}

Eigen::Isometry3f SectionFromSpecimen(const MethodResult& m, const Eigen::Vector3d& rest_axis,
                                      double h, const Rig& rig) {
  const SpecimenFrame s = MakeSectionFrame(m.cylinder, rest_axis, rig.specimen, rig.lasers);
  const Eigen::Vector3d p = s.T_specimen_world * m.cylinder.point;
  const Eigen::Vector3d d = s.T_specimen_world.linear() * m.cylinder.axis;
  const Eigen::Vector3d at = p + (h - p.y()) / d.y() * d;  // the fitted axis at height h
  const Eigen::Isometry3d T = Eigen::Translation3d(-at.x(), 0., -at.z()) * s.T_specimen_world *
                              m.frame.T_specimen_world.inverse();
  return T.cast<float>();
}

std::vector<float> MergedSigma(const PairClouds& clouds, const std::string& ref, const Rig& rig,
                               const PipelineOptions& o,
                               const std::map<std::string, std::vector<float>>& sigmas) {
  if (!o.WeighsFits()) return {};
  std::vector<std::string> order = {ref};
  for (const StereoPair& p : rig.pairs) {
    if (p.id != ref) order.push_back(p.id);
  }
  std::vector<float> merged;
  for (const std::string& id : order) {
    const auto s = sigmas.find(id);
    if (s == sigmas.end() || s->second.size() != clouds.at(id).size()) return {};
    merged.insert(merged.end(), s->second.begin(), s->second.end());
  }
  return merged;
}

void MeasureCorrected(const PairClouds& clouds, const std::string& ref, const Rig& rig,
                      const PipelineOptions& o, FrameResult& out,
                      const std::map<std::string, std::vector<float>>& sigmas,
                      const FitStarts& starts, const std::optional<Eigen::Vector3d>& rest_axis) {
  // Stage 4: stagger of every other pair against the reference pair.
  auto t = Clock::now();
  const std::vector<Eigen::Vector3f>& reference = clouds.at(ref);
  std::vector<Eigen::Vector3f> merged = reference;
  std::vector<float> merged_sigma = MergedSigma(clouds, ref, rig, o, sigmas);
  for (const StereoPair& p : rig.pairs) {
    if (p.id == ref) continue;
    const std::vector<Eigen::Vector3f>& pts = clouds.at(p.id);
    StaggerSigmas weights;
    if (o.WeighsStagger() && sigmas.count(ref) && sigmas.count(p.id)) {
      weights = {sigmas.at(ref), sigmas.at(p.id)};
    }
    const StaggerResult s =
        EstimatePairStagger(reference, pts, p.id, ref, rig, o, weights, starts, out);
    out.stagger[p.id] = s;
    const Eigen::Vector3f shift = s.shift.cast<float>();
    for (const Eigen::Vector3f& q : pts) merged.push_back(q + shift);
  }
  out.timings.push_back({"stagger", Since(t)});
  out.corrected.method = Method::kCorrected;
  MeasureMethod(out.corrected, merged, rig, o, true, "corrected", out.timings, merged_sigma,
                starts.cylinder, rest_axis);
}

}  // namespace tubescope
