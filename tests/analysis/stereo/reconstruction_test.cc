// Stereo reconstruction and the cylinder fit on a rendered undeformed frame, with the exact
// calibration, against the simulator's surface.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "acquisition/sim/render.h"
#include "acquisition/sim/true_calibration.h"
#include "analysis/fit/cylinder_fit.h"
#include "analysis/stereo/stereo_reconstruction.h"

namespace tubescope {
namespace {

struct Frame0 {
  sim::SimRig rig{sim::Preset("undeformed")};
  Calibration cal = sim::TrueCalibration(rig);
  std::vector<cv::Mat> images;
  std::vector<PairCloud> clouds;
};

const Frame0& Reconstructed() {
  static Frame0* f = [] {
    auto* out = new Frame0;
    const sim::Scene scene = out->rig.FrameScene(0);
    std::vector<cv::Mat>& images = out->images;
    for (std::size_t i = 0; i < out->rig.cameras().size(); ++i) {
      const sim::SimCamera& cam = out->rig.cameras()[i];
      sim::RenderOptions o;
      o.noise_key = 77 + i;
      images.push_back(sim::Render(scene, cam, sim::RayGrid(cam.intrinsics, 2), o));
    }
    StereoOptions sgbm;  // SGBM's dense clouds (the DIC matcher's: DicPointsLieOnTheTrueSurface)
    sgbm.matcher = Matcher::kSgbm;
    for (const StereoPair& p : out->rig.rig().pairs) {
      const PairCalibration& pc = *out->cal.Pair(p.id);
      out->clouds.push_back(ReconstructPair(images[p.left], images[p.right],
                                            *out->cal.Camera(pc.left), *out->cal.Camera(pc.right),
                                            pc, out->rig.rig().specimen.roi_world, sgbm));
    }
    return out;
  }();
  return *f;
}

TEST(StereoReconstruction, DisparityRangeCoversTheRoi) {
  const Frame0& f = Reconstructed();
  for (const PairCloud& c : f.clouds) {
    EXPECT_GT(c.min_disparity, 150) << c.pair;
    EXPECT_EQ(c.num_disparities % 16, 0);
    EXPECT_LE(c.num_disparities, 256) << c.pair;
  }
}

TEST(StereoReconstruction, PointsLieOnTheTrueSurface) {
  const Frame0& f = Reconstructed();
  const sim::Specimen s = f.rig.SpecimenAt(0);
  for (const PairCloud& c : f.clouds) {
    ASSERT_GT(c.points.size(), 200000u) << c.pair;
    std::vector<double> err, signed_err;
    for (const Eigen::Vector3f& p : c.points) {
      signed_err.push_back(s.Implicit(p.cast<double>()));
      err.push_back(std::abs(signed_err.back()));
    }
    std::sort(err.begin(), err.end());
    std::sort(signed_err.begin(), signed_err.end());
    std::printf("pair %s signed error: 5%% %.3f, 25%% %.3f, median %.3f, 75%% %.3f, 95%% %.3f mm\n",
                c.pair.c_str(), signed_err[err.size() / 20], signed_err[err.size() / 4],
                signed_err[err.size() / 2], signed_err[err.size() * 3 / 4],
                signed_err[err.size() * 19 / 20]);
    const double median = err[err.size() / 2], p95 = err[err.size() * 95 / 100];
    (void)p95;
    std::printf("pair %s: %zu points, |distance to surface| median %.3f mm, 95%% %.3f mm, %.2f s\n",
                c.pair.c_str(), c.points.size(), median, p95, c.seconds);
    // The bulk of the cloud lies on the surface; the tail (~6 %) is SGBM streaks at the
    // silhouettes (foreground fattening onto the backdrop), for the filter stage to remove.
    const double within_1mm =
        static_cast<double>(std::lower_bound(err.begin(), err.end(), 1.0) - err.begin()) /
        err.size();
    std::printf("pair %s: %.1f %% of the points within 1 mm of the surface\n", c.pair.c_str(),
                100. * within_1mm);
    EXPECT_LT(std::abs(signed_err[err.size() / 2]), 0.15) << c.pair << ": median bias";
    EXPECT_LT(median, 0.35) << c.pair;
    EXPECT_GT(within_1mm, 0.88) << c.pair;
  }
}

TEST(CylinderFit, RecoversTheUndeformedSpecimen) {
  const Frame0& f = Reconstructed();
  std::vector<Eigen::Vector3f> merged;
  for (const PairCloud& c : f.clouds) merged.insert(merged.end(), c.points.begin(), c.points.end());
  const CylinderFit fit =
      FitCylinder(merged, {}, {}, {.prefer_direction = f.rig.rig().specimen.up_world});
  ASSERT_TRUE(fit.ok) << fit.message;
  const sim::Specimen s = f.rig.SpecimenAt(0);
  const double angle_deg = std::acos(std::min(1., fit.axis.dot(s.axis))) * 180. / M_PI;
  // Distance of the fitted axis point from the true axis.
  const Eigen::Vector3d d = fit.point - s.base_world;
  const double offset = (d - d.dot(s.axis) * s.axis).norm();
  std::printf("axis %.4f deg, radius %+.3f mm, axis offset %.3f mm, rms %.3f mm, %d iterations\n",
              angle_deg, fit.radius_mm - s.radius_mm, offset, fit.rms_mm, fit.iterations);
  EXPECT_LT(angle_deg, 0.1);
  EXPECT_NEAR(fit.radius_mm, s.radius_mm, 0.2);
  EXPECT_LT(offset, 0.5);
}

TEST(CylinderFit, RejectsTooFewPoints) {
  const CylinderFit fit = FitCylinder({{0.f, 0.f, 0.f}, {1.f, 0.f, 0.f}});
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.message.find("too few points"), std::string::npos);
}

}  // namespace
}  // namespace tubescope

namespace tubescope {
namespace {

// The DIC matcher's points against the true surface (same frame, exact calibration):
// no bias (the bar: median signed distance within +-0.01 mm), a narrow spread, a sigma
// per point, and the affine subset's curvature bias that the correction removes.
struct DicCloudStats {
  std::size_t points = 0, attempts = 0;
  double p05 = 0., median = 0., p95 = 0., rms = 0., sigma_median = 0.;
};

DicCloudStats DicStats(const Frame0& f, const StereoPair& p, const StereoOptions& o) {
  const PairCalibration& pc = *f.cal.Pair(p.id);
  const PairCloud c =
      ReconstructPair(f.images[p.left], f.images[p.right], *f.cal.Camera(pc.left),
                      *f.cal.Camera(pc.right), pc, f.rig.rig().specimen.roi_world, o);
  EXPECT_EQ(c.sigma_px.size(), c.points.size());
  EXPECT_EQ(c.disparity_px.size(), c.points.size());
  DicCloudStats st;

  st.points = c.points.size();
  st.attempts = c.refine_attempts;
  if (c.points.empty()) return st;
  const sim::Specimen s = f.rig.SpecimenAt(0);
  std::vector<double> e;
  for (const Eigen::Vector3f& q : c.points) {
    e.push_back(s.Implicit(q.cast<double>()));
    st.rms += e.back() * e.back();
  }
  std::sort(e.begin(), e.end());
  std::vector<float> sig = c.sigma_px;
  std::sort(sig.begin(), sig.end());
  st.p05 = e[e.size() / 20], st.median = e[e.size() / 2], st.p95 = e[e.size() * 19 / 20];
  st.rms = std::sqrt(st.rms / e.size());
  st.sigma_median = sig[sig.size() / 2];
  std::printf(
      "pair %s (dic, %s images%s): %zu of %zu grid points kept, signed distance 5%% %.3f, median "
      "%+.4f, 95%% %.3f mm, RMS %.3f mm; sigma median %.4f px, noise %.2f; %.2f s, "
      "%.1f iterations\n",
      c.pair.c_str(), ToString(o.dic_images).c_str(),
      o.curvature_correction ? "" : ", no curvature correction", st.points, st.attempts, st.p05,
      st.median, st.p95, st.rms, st.sigma_median, c.noise_sigma, c.seconds,
      double(c.refine_iterations) / c.refine_attempts);
  return st;
}

// Both variants: subsets in the rectified images, and on the raw images' own pixels.
class DicImageVariant : public ::testing::TestWithParam<const char*> {};

TEST_P(DicImageVariant, DicPointsLieOnTheTrueSurface) {
  const Frame0& f = Reconstructed();
  StereoOptions o;
  o.matcher = Matcher::kDic;
  o.dic_images = options::Parse<DicImages>(GetParam(), "dic_images");
  for (const StereoPair& p : f.rig.rig().pairs) {
    const DicCloudStats st = DicStats(f, p, o);
    EXPECT_GT(st.points, 20000u) << p.id;
    EXPECT_GT(st.points, st.attempts * 7 / 10) << p.id;
    EXPECT_LE(std::abs(st.median), 0.01) << p.id << ": median bias";
    // SGBM's points on the same images: 5 % / 95 % at -0.65 / +2.6 mm (the test above).
    EXPECT_GT(st.p05, -0.3) << p.id;
    EXPECT_LT(st.p95, 0.3) << p.id;
    EXPECT_GT(st.sigma_median, 0.f);
    EXPECT_LT(st.sigma_median, 0.05) << p.id;

    o.curvature_correction = false;
    const DicCloudStats biased = DicStats(f, p, o);
    o.curvature_correction = true;
    EXPECT_LT(biased.median, st.median - 0.01) << p.id << ": the bias the correction removes";
  }
}

// Pixel locking against the truth (the bar): each point's disparity beside the true
// disparity of its left rectified pixel (the pixel's ray through the point, intersected with the
// simulator's surface). A matcher that locks pulls disparities towards integers (or its
// quantization steps): the histogram of their fractional parts then departs from the true
// disparities' histogram over the same pixels, bin by bin (a rendered scene's own disparities are
// not uniform, so the truth is the reference, not a flat histogram).
struct LockingStats {
  std::size_t points = 0;
  double worst_ratio_off = 0.;    // max over the 16 bins of |measured / true count - 1|
  double worst_bin_bias_px = 0.;  // max over the bins (by true fraction) of |mean error|
  double rms_px = 0.;
};

LockingStats Locking(const Frame0& f, const StereoPair& p, const PairCloud& c, int every) {
  const PairCalibration& pc = *f.cal.Pair(p.id);
  const CameraCalibration& left = *f.cal.Camera(pc.left);
  const Eigen::Isometry3d world_rect = WorldFromRectified(left, pc);
  const Eigen::Isometry3d rect_world = world_rect.inverse();
  const double fb = -pc.P2.at<double>(0, 3);
  const sim::Specimen s = f.rig.SpecimenAt(0);
  int measured[16] = {0}, truth[16] = {0}, in_bin[16] = {0};
  double bias[16] = {0.};
  LockingStats st;
  const auto bin = [](double d) { return static_cast<int>((d - std::floor(d)) * 16.) % 16; };
  for (std::size_t i = 0; i < c.points.size(); i += every) {
    const Eigen::Vector3d w = c.points[i].cast<double>();
    if (std::abs(s.Implicit(w)) > 1.) continue;  // not on the tube (the foundation plate)
    const Eigen::Vector3d q = rect_world * w;
    const double d = c.disparity_px.empty() ? fb / q.z() : c.disparity_px[i];
    const sim::Ray ray{world_rect.translation(), (w - world_rect.translation()).normalized()};
    const auto t = s.Intersect(ray, 1e5);
    if (!t) continue;
    const double z_true = (rect_world * (ray.origin + *t * ray.dir)).z();
    if (std::abs(z_true - q.z()) > 3.) continue;  // the far side or a grazing miss
    const double d_true = fb / z_true, e = d - d_true;
    ++measured[bin(d)];
    ++truth[bin(d_true)];
    ++in_bin[bin(d_true)];
    bias[bin(d_true)] += e;
    st.rms_px += e * e;
    ++st.points;
  }
  st.rms_px = std::sqrt(st.rms_px / std::max<std::size_t>(1, st.points));
  for (int b = 0; b < 16; ++b) {
    st.worst_ratio_off =
        std::max(st.worst_ratio_off, std::abs(double(measured[b]) / std::max(1, truth[b]) - 1.));
    st.worst_bin_bias_px =
        std::max(st.worst_bin_bias_px, std::abs(bias[b] / std::max(1, in_bin[b])));
  }
  std::printf(
      "pair %s: %zu points, fractional-part histogram vs the truth's: worst bin %+.0f %%, "
      "worst mean error of a bin %.4f px, RMS error %.4f px\n",
      p.id.c_str(), st.points, 100. * st.worst_ratio_off, st.worst_bin_bias_px, st.rms_px);
  return st;
}

TEST_P(DicImageVariant, DicDisparitiesDoNotLockToPixelsOnARenderedFrame) {
  const Frame0& f = Reconstructed();
  StereoOptions o;
  o.matcher = Matcher::kDic;
  o.dic_images = options::Parse<DicImages>(GetParam(), "dic_images");
  for (std::size_t k = 0; k < f.rig.rig().pairs.size(); ++k) {
    const StereoPair& p = f.rig.rig().pairs[k];
    const PairCalibration& pc = *f.cal.Pair(p.id);
    const PairCloud dic =
        ReconstructPair(f.images[p.left], f.images[p.right], *f.cal.Camera(pc.left),
                        *f.cal.Camera(pc.right), pc, f.rig.rig().specimen.roi_world, o);
    std::printf("DIC ");
    const LockingStats d = Locking(f, p, dic, 1);
    EXPECT_GT(d.points, 15000u) << p.id;
    EXPECT_LE(d.worst_ratio_off, 0.2) << p.id << ": the issue's bar, every bin within 20 %";
    // Nor a sawtooth in the error against the true fraction: DIC codes match to 0.01 px.
    EXPECT_LE(d.worst_bin_bias_px, 0.01) << p.id;
    std::printf("SGBM ");
    const LockingStats g = Locking(f, p, f.clouds[k], 10);
    // The test sees locking where there is some: SGBM's parabola on aggregated costs.
    EXPECT_GT(g.worst_ratio_off, 0.2) << p.id;
  }
}

std::string VariantName(const ::testing::TestParamInfo<const char*>& variant) {
  return variant.param;
}
INSTANTIATE_TEST_SUITE_P(StereoReconstruction, DicImageVariant,
                         ::testing::Values("rectified", "raw"), VariantName);

}  // namespace
}  // namespace tubescope
