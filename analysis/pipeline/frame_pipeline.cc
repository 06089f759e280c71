#include "analysis/pipeline/frame_pipeline.h"

#include <array>
#include <chrono>
#include <future>

#include <fmt/core.h>

#include "analysis/pipeline/frame_uncertainty.h"
#include "analysis/pipeline/measure_clouds.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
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

}  // namespace

FilterOptions PairFilterOptions(const FilterOptions& base, const PairCloud& cloud) {
  // The DIC grid (grid_spacing_mm > 0) is sparser than the filter's voxels: they grow to its
  // spacing, and its outliers are gone already (on the grid, where its spacing on the surface,
  // 3x wider at grazing views, does not matter).
  FilterOptions filter = base;
  if (cloud.grid_spacing_mm > 0.) {
    if (filter.voxel_mm > 0.) filter.voxel_mm = std::max(filter.voxel_mm, cloud.grid_spacing_mm);
    filter.outlier = OutlierTest::kNone;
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

namespace {

// One pair's stereo points and filtered cloud, with the two stages' times.
struct PairWork {
  std::string id;
  PairCloud cloud;
  FilterResult filtered;
  double stereo_s = 0., filter_s = 0.;
};

// The pair's left and right images; Error naming the camera when one is missing or not the
// size its calibration expects.
std::array<const cv::Mat*, 2> PairImages(const std::map<std::string, cv::Mat>& images,
                                         const Calibration& cal, const StereoPair& p) {
  const PairCalibration& pc = *cal.Pair(p.id);
  std::array<const cv::Mat*, 2> img = {nullptr, nullptr};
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
  return img;
}

// Stages 1-3 and 2 for one pair: stereo, then the filters (with each point's matching sigma
// along the surface normal where a fit is weighted).
PairWork MeasurePair(const std::array<const cv::Mat*, 2>& img, const StereoPair& p,
                     const PreparedCalibration& prepared, const Rig& rig,
                     const PipelineOptions& o) {
  const Calibration& cal = prepared.calibration();
  PairWork w;
  w.id = p.id;
  auto t = Clock::now();
  const PairCalibration& c = *cal.Pair(p.id);
  w.cloud = ReconstructPair(*img[0], *img[1], *cal.Camera(c.left), *cal.Camera(c.right), c,
                            rig.specimen.roi_world, o.stereo, prepared.maps(p.id));
  w.stereo_s = Since(t);
  t = Clock::now();
  const std::vector<float> sigma =
      o.WeighsFits() || o.WeighsStagger()
          ? NormalSigmaMm(w.cloud, cal.Camera(c.left)->T_world_cam.translation(), rig)
          : std::vector<float>();
  w.filtered = FilterCloud(w.cloud.points, PairFilterOptions(o.filter, w.cloud), sigma);
  w.filter_s = Since(t);
  return w;
}

// Every pair on its own thread (SGBM and the filters are mostly serial): their filtered clouds,
// their matches (for the matching uncertainty), the counts and timings in `out`. Error naming
// the pair when one keeps fewer than min_pair_points.
void MeasurePairs(const std::map<std::string, cv::Mat>& images, const PreparedCalibration& prepared,
                  const Rig& rig, const PipelineOptions& o, FrameResult& out, PairClouds& clouds,
                  std::map<std::string, PairCloud>& raw) {
  const auto t0 = Clock::now();
  std::vector<std::future<PairWork>> work;
  for (const StereoPair& p : rig.pairs) {
    const auto img = PairImages(images, prepared.calibration(), p);
    work.push_back(std::async(std::launch::async,
                              [&, img, p] { return MeasurePair(img, p, prepared, rig, o); }));
  }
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
}

// The warnings of a measured frame: the corrected mesh's failure and each section's note.
void CollectWarnings(FrameResult& out) {
  if (!out.corrected.mesh.ok) out.warnings.push_back("mesh: " + out.corrected.mesh.message);
  for (const Section& s : out.corrected.sections) {
    if (!s.note.empty())
      out.warnings.push_back(fmt::format("section {:g} mm: {}", s.height_mm, s.note));
  }
}

}  // namespace

FrameResult ProcessFrame(const std::map<std::string, cv::Mat>& images,
                         const PreparedCalibration& prepared, const Rig& rig,
                         const PipelineOptions& o,
                         const std::optional<Eigen::Vector3d>& rest_axis) {
  FrameResult out;
  out.rest_axis = rest_axis;
  const std::string ref = o.reference_pair.empty() ? rig.pairs.at(0).id : o.reference_pair;
  bool have_ref = false;
  for (const StereoPair& p : rig.pairs) have_ref |= p.id == ref;
  if (!have_ref) throw Error("reference pair '" + ref + "' is not a pair of the rig");
  out.reference_pair = ref;
  PairClouds clouds;
  std::map<std::string, PairCloud> raw;
  MeasurePairs(images, prepared, rig, o, out, clouds, raw);

  // The uncorrected method needs no stagger: measured on a thread of its own meanwhile.
  std::vector<Eigen::Vector3f> merged_raw = clouds[ref];
  for (const StereoPair& p : rig.pairs) {
    if (p.id != ref) merged_raw.insert(merged_raw.end(), clouds[p.id].begin(), clouds[p.id].end());
  }
  const std::vector<float> merged_raw_sigma = MergedSigma(clouds, ref, rig, o, out.filtered_sigma);
  out.uncorrected.method = Method::kUncorrected;
  std::vector<StageTiming> uncorrected_timings;
  auto uncorrected = std::async(std::launch::async, [&] {
    MeasureMethod(out.uncorrected, merged_raw, rig, o, o.mesh_uncorrected, "uncorrected",
                  uncorrected_timings, merged_raw_sigma, std::nullopt, rest_axis);
  });
  try {
    MeasureCorrected(clouds, ref, rig, o, out, out.filtered_sigma, {}, rest_axis);
    const auto t = Clock::now();
    EstimateUncertainty(out, clouds, raw, prepared.calibration(), rig, o);
    if (o.uncertainty.samples > 0) out.timings.push_back({"uncertainty", Since(t)});
  } catch (...) {
    uncorrected.wait();  // it refers to this frame's data
    throw;
  }
  uncorrected.get();
  out.filtered_clouds = std::move(clouds);
  out.timings.insert(out.timings.end(), uncorrected_timings.begin(), uncorrected_timings.end());
  CollectWarnings(out);
  return out;
}

}  // namespace tubescope
