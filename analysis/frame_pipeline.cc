#include "analysis/frame_pipeline.h"

#include <chrono>
#include <future>

#include <fmt/core.h>

#include "analysis/frame_uncertainty.h"
#include "analysis/learned_stagger.h"
#include "analysis/stagger_net.h"
#include "core/error.h"

namespace tubescope {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// `sigma` (null, or one per merged point): the cylinder and section circle fits' weights.
void Measure(MethodOutput& m, const std::vector<Eigen::Vector3f>& merged, const Rig& rig,
             const PipelineOptions& o, bool mesh, const std::string& label,
             std::vector<StageTiming>& timings, const std::vector<float>* sigma) {
  auto t = Clock::now();
  CylinderFitOptions co = o.cylinder;
  co.prefer_direction = rig.specimen.up_world;
  m.cylinder = FitCylinder(merged, co, sigma);
  if (!m.cylinder.converged) {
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
    m.mesh = o.mesher == "poisson" ? BuildSurfaceMesh(m.points, Eigen::Vector3d::Zero(),
                                                      Eigen::Vector3d::UnitY(), o.mesh)
                                   : BuildHeightFieldMesh(m.points, Eigen::Vector3d::Zero(),
                                                          Eigen::Vector3d::UnitY(), o.height_field);
    if (m.mesh.ok) {
      SetRadialDeviation(m.mesh.mesh, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(),
                         m.cylinder.radius_mm);
    }
    timings.push_back({"mesh_" + label, Since(t)});
  }
  t = Clock::now();
  for (double h : rig.specimen.sections_mm) {
    m.sections.push_back(
        MeasureSection(m.points, mesh && m.mesh.ok ? &m.mesh.mesh : nullptr, h, o.section, sigma));
  }
  timings.push_back({"sections_" + label, Since(t)});
}

// Stage 4 for one pair: the estimates the options ask for; returns the one applied.
StaggerResult EstimatePairStagger(const std::vector<Eigen::Vector3f>& reference,
                                  const std::vector<Eigen::Vector3f>& pts, const std::string& pair,
                                  const std::string& ref, const Rig& rig, const PipelineOptions& o,
                                  const StaggerSigmas& sigmas, FrameOutput& out) {
  const Eigen::Vector3d& base = rig.specimen.base_point_world;
  const Eigen::Vector3d& up = rig.specimen.up_world;
  auto check = [&](const StaggerResult& s, const char* method) {
    if (!s.ok) {
      throw Error(fmt::format("stagger correction ({}) of pair {} onto pair {}: {}", method, pair,
                              ref, s.message));
    }
  };
  StaggerResult geometric, learned;
  if (o.stagger_method != "learned") {
    const auto t = Clock::now();
    StaggerOptions so = o.stagger;
    if (const auto start = o.stagger_starts.find(pair); start != o.stagger_starts.end()) {
      so.start = start->second;
    }
    geometric = EstimateStagger(reference, pts, base, up, so, sigmas);
    check(geometric, "geometric");
    out.stagger_estimates.push_back({pair, "geometric", geometric.shift, Since(t)});
  }
  if (o.stagger_method != "geometric") {
    const auto t = Clock::now();
    const auto net = StaggerNet::Shared(StaggerModelPath(o.stagger_model));
    LearnedStaggerOptions how;
    if (const auto start = o.stagger_starts.find(pair); start != o.stagger_starts.end()) {
      how.iterations = 1;  // a calibration draw: one pass from the frame's own estimate
      how.start = start->second.shift;
    }
    learned = EstimateStaggerLearned(reference, pts, base, up, o.stagger, *net, how);
    check(learned, "learned");
    out.stagger_estimates.push_back({pair, "learned", learned.shift, Since(t)});
  }
  return o.stagger_method == "learned" ? learned : geometric;
}

// Each DIC point's matching sigma along the surface normal (mm, MatchingSigmaAlong), the
// normal taken as the horizontal direction from the rig's nominal axis. Empty for clouds
// without sigmas.
std::vector<float> NormalSigmaMm(const PairCloud& c, const Eigen::Vector3d& camera,
                                 const Rig& rig) {
  std::vector<float> sigma;
  if (c.sigma_px.size() != c.points.size() || c.disparity_px.size() != c.points.size()) {
    return sigma;
  }
  const Eigen::Vector3d up = rig.specimen.up_world.normalized();
  sigma.resize(c.points.size());
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const Eigen::Vector3d p = c.points[i].cast<double>();
    Eigen::Vector3d n = p - rig.specimen.base_point_world;
    n -= n.dot(up) * up;
    sigma[i] = static_cast<float>(
        MatchingSigmaAlong(p, camera, c.disparity_px[i], c.sigma_px[i], n.normalized()));
  }
  return sigma;
}

// The sigmas of the merged cloud (the reference pair's points, then each other pair's in the
// rig's order) when the cylinder and section fits are weighted; empty otherwise or when a pair
// has none.
std::vector<float> MergedSigma(const PairClouds& clouds, const std::string& ref, const Rig& rig,
                               const PipelineOptions& o,
                               const std::map<std::string, std::vector<float>>* sigmas) {
  if (!o.WeighsFits() || !sigmas) return {};
  std::vector<std::string> order = {ref};
  for (const StereoPair& p : rig.pairs) {
    if (p.id != ref) order.push_back(p.id);
  }
  std::vector<float> merged;
  for (const std::string& id : order) {
    const auto s = sigmas->find(id);
    if (s == sigmas->end() || s->second.size() != clouds.at(id).size()) return {};
    merged.insert(merged.end(), s->second.begin(), s->second.end());
  }
  return merged;
}

}  // namespace

void MeasureCorrected(const PairClouds& clouds, const std::string& ref, const Rig& rig,
                      const PipelineOptions& o, FrameOutput& out,
                      const std::map<std::string, std::vector<float>>* sigmas) {
  // Stage 4: stagger of every other pair against the reference pair.
  auto t = Clock::now();
  const std::vector<Eigen::Vector3f>& reference = clouds.at(ref);
  std::vector<Eigen::Vector3f> merged = reference;
  std::vector<float> merged_sigma = MergedSigma(clouds, ref, rig, o, sigmas);
  for (const StereoPair& p : rig.pairs) {
    if (p.id == ref) continue;
    const std::vector<Eigen::Vector3f>& pts = clouds.at(p.id);
    StaggerSigmas weights;
    if (o.WeighsStagger() && sigmas && sigmas->count(ref) && sigmas->count(p.id)) {
      weights = {&sigmas->at(ref), &sigmas->at(p.id)};
    }
    const StaggerResult s = EstimatePairStagger(reference, pts, p.id, ref, rig, o, weights, out);
    out.stagger[p.id] = s;
    const Eigen::Vector3f shift = s.shift.cast<float>();
    for (const Eigen::Vector3f& q : pts) merged.push_back(q + shift);
  }
  out.timings.push_back({"stagger", Since(t)});
  out.corrected.method = Method::kCorrected;
  Measure(out.corrected, merged, rig, o, true, "corrected", out.timings,
          merged_sigma.empty() ? nullptr : &merged_sigma);
}

void PipelineOptions::Check(const Rig& rig) const {
  options::CheckWithin("stereo", stereo);
  options::CheckWithin("filter", filter);
  options::CheckWithin("stagger", stagger);
  options::CheckWithin("cylinder", cylinder);
  options::Expect(mesher == "height_field" || mesher == "poisson", "mesher", mesher,
                  "height_field or poisson");
  options::CheckWithin("height_field", height_field);
  options::CheckWithin("mesh", mesh);
  options::CheckWithin("section", section);
  options::CheckWithin("uncertainty", uncertainty);
  options::Expect(fit_weights == "none" || fit_weights == "fits" || fit_weights == "stagger" ||
                      fit_weights == "all",
                  "fit_weights", fit_weights, "none, fits, stagger or all");
  options::Expect(
      stagger_method == "geometric" || stagger_method == "learned" || stagger_method == "both",
      "stagger_method", stagger_method, "geometric, learned or both");
  std::string pairs;
  for (const StereoPair& p : rig.pairs) pairs += (pairs.empty() ? "" : ", ") + p.id;
  options::Expect(reference_pair.empty() || rig.Pair(reference_pair) != nullptr, "reference_pair",
                  reference_pair, "a pair of the rig (" + pairs + ")");
  options::Expect(min_pair_points >= 1, "min_pair_points", min_pair_points, "a number >= 1");
}

FilterOptions PairFilterOptions(const FilterOptions& base, const PairCloud& cloud) {
  // The DIC grid (grid_spacing_mm > 0) is sparser than the filter's voxels: they grow to its
  // spacing, and its outliers are gone already (on the grid, where its spacing on the surface,
  // 3x wider at grazing views, does not matter).
  FilterOptions filter = base;
  if (cloud.grid_spacing_mm > 0.) {
    if (filter.voxel_mm > 0.) filter.voxel_mm = std::max(filter.voxel_mm, cloud.grid_spacing_mm);
    filter.outlier = "none";
  }
  return filter;
}

PreparedCalibration::PreparedCalibration(const Calibration& calibration, const Rig& rig,
                                         bool float_maps)
    : calibration_(calibration) {
  for (const StereoPair& p : rig.pairs) {
    const PairCalibration* pc = calibration_.Pair(p.id);
    if (!pc) throw Error("calibration has no pair " + p.id + " (run tubescope calibrate again)");
    const CameraCalibration* l = calibration_.Camera(pc->left);
    const CameraCalibration* r = calibration_.Camera(pc->right);
    if (!l || !r) throw Error("calibration of pair " + p.id + " names a camera it does not have");
    maps_[p.id] = MakeRectifyMaps(*l, *r, *pc, float_maps);
  }
}

FrameOutput ProcessFrame(const std::map<std::string, cv::Mat>& images,
                         const PreparedCalibration& prepared, const Rig& rig,
                         const PipelineOptions& o) {
  FrameOutput out;
  const Calibration& cal = prepared.calibration();
  const std::string ref = o.reference_pair.empty() ? rig.pairs.at(0).id : o.reference_pair;
  bool have_ref = false;
  for (const StereoPair& p : rig.pairs) have_ref |= p.id == ref;
  if (!have_ref) throw Error("reference pair '" + ref + "' is not a pair of the rig");
  out.reference_pair = ref;

  // Stages 1-3 and 2: each pair on its own thread (SGBM and the filters are mostly serial).
  auto t0 = Clock::now();
  struct PairWork {
    std::string id;
    PairCloud cloud;
    FilterResult filtered;
    double stereo_s = 0., filter_s = 0.;
  };
  std::vector<std::future<PairWork>> work;
  for (const StereoPair& p : rig.pairs) {
    const PairCalibration& pc = *cal.Pair(p.id);
    const cv::Mat* img[2] = {nullptr, nullptr};
    for (int side = 0; side < 2; ++side) {
      const std::string& cam = side == 0 ? pc.left : pc.right;
      const auto it = images.find(cam);
      if (it == images.end() || it->second.empty()) {
        throw Error("camera " + cam + " (pair " + p.id + "): no image for this frame");
      }
      const cv::Size expected = cal.Camera(cam)->image_size;
      if (it->second.size() != expected) {
        throw Error(fmt::format(
            "camera {} (pair {}): image is {} x {} px, the calibration expects "
            "{} x {}",
            cam, p.id, it->second.cols, it->second.rows, expected.width, expected.height));
      }
      img[side] = &it->second;
    }
    work.push_back(std::async(std::launch::async, [&, img, p] {
      PairWork w;
      w.id = p.id;
      auto t = Clock::now();
      const PairCalibration& c = *cal.Pair(p.id);
      w.cloud = ReconstructPair(*img[0], *img[1], *cal.Camera(c.left), *cal.Camera(c.right), c,
                                rig.specimen.roi_world, o.stereo, &prepared.maps(p.id));
      w.stereo_s = Since(t);
      t = Clock::now();
      // Only sigma-weighted fits need them.
      const std::vector<float> sigma =
          o.WeighsFits() || o.WeighsStagger()
              ? NormalSigmaMm(w.cloud, cal.Camera(c.left)->T_world_cam.translation(), rig)
              : std::vector<float>();
      w.filtered = FilterCloud(w.cloud.points, PairFilterOptions(o.filter, w.cloud),
                               sigma.empty() ? nullptr : &sigma);
      w.filter_s = Since(t);
      return w;
    }));
  }
  PairClouds clouds;
  std::map<std::string, PairCloud> raw;  // the matches, for the matching uncertainty
  for (auto& f : work) {
    PairWork w = f.get();
    out.timings.push_back({"stereo_" + w.id, w.stereo_s});
    out.timings.push_back({"filter_" + w.id, w.filter_s});
    out.raw_points[w.id] = w.cloud.points.size();
    out.filtered_points[w.id] = w.filtered.points.size();
    if (w.filtered.points.size() < o.min_pair_points) {
      throw Error(
          fmt::format("pair {}: {} points in the ROI box after the filters ({} from stereo), "
                      "at least {} needed",
                      w.id, w.filtered.points.size(), w.cloud.points.size(), o.min_pair_points));
    }
    clouds[w.id] = std::move(w.filtered.points);
    if (!w.filtered.sigma.empty()) out.filtered_sigma[w.id] = std::move(w.filtered.sigma);
    raw[w.id] = std::move(w.cloud);
  }
  out.timings.push_back({"stereo_and_filters", Since(t0)});

  // The uncorrected method needs no stagger: measured on a thread of its own meanwhile.
  std::vector<Eigen::Vector3f> merged_raw = clouds[ref];
  for (const StereoPair& p : rig.pairs) {
    if (p.id != ref) merged_raw.insert(merged_raw.end(), clouds[p.id].begin(), clouds[p.id].end());
  }
  const std::vector<float> merged_raw_sigma = MergedSigma(clouds, ref, rig, o, &out.filtered_sigma);
  out.uncorrected.method = Method::kUncorrected;
  std::vector<StageTiming> uncorrected_timings;
  auto uncorrected = std::async(std::launch::async, [&] {
    Measure(out.uncorrected, merged_raw, rig, o, o.mesh_uncorrected, "uncorrected",
            uncorrected_timings, merged_raw_sigma.empty() ? nullptr : &merged_raw_sigma);
  });

  try {
    MeasureCorrected(clouds, ref, rig, o, out, &out.filtered_sigma);
    const auto t = Clock::now();
    EstimateUncertainty(out, clouds, raw, cal, rig, o);
    if (o.uncertainty.samples > 0) out.timings.push_back({"uncertainty", Since(t)});
  } catch (...) {
    uncorrected.wait();  // it refers to this frame's data
    throw;
  }
  uncorrected.get();
  out.filtered_clouds = std::move(clouds);
  out.timings.insert(out.timings.end(), uncorrected_timings.begin(), uncorrected_timings.end());
  if (!out.corrected.mesh.ok) out.warnings.push_back("mesh: " + out.corrected.mesh.message);
  for (const Section& s : out.corrected.sections) {
    if (!s.note.empty())
      out.warnings.push_back(fmt::format("section {:g} mm: {}", s.height_mm, s.note));
  }
  return out;
}

std::vector<Measurement> FrameMeasurements(int frame, const FrameOutput& out) {
  std::vector<Measurement> m;
  for (const MethodOutput* mo : {&out.uncorrected, &out.corrected}) {
    for (const Section& s : mo->sections) {
      if (s.mesh_width_mm) {
        m.push_back({frame, s.height_mm, *s.mesh_width_mm, mo->method, Estimator::kMesh,
                     mo->cylinder.rms_mm, s.mesh_sigma});
      }
      if (s.fit_diameter_mm) {
        m.push_back({frame, s.height_mm, *s.fit_diameter_mm, mo->method, Estimator::kFit,
                     s.fit_rms_mm, s.fit_sigma});
      }
    }
  }
  return m;
}

}  // namespace tubescope
