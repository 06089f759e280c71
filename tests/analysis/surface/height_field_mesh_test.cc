// The height-field mesher: on synthetic points of a partly seen, bulged tube (exact answers),
// and against Poisson on a rendered frame of the simulator (radial error of the vertices
// against the true surface, section widths, time), printed as a table.
#include "analysis/surface/height_field_mesh.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <fmt/core.h>

#include "acquisition/sim/true_calibration.h"
#include "analysis/pipeline/frame_pipeline.h"
#include "analysis/surface/sections.h"
#include "tests/testing/render_frame.h"

namespace tubescope {
namespace {

constexpr double kR = 101.5;

// A bulge of 1.5 mm at h = 300 mm, angle 0 (the +X laser side).
double TrueRadius(double theta, double h) {
  return kR + 1.5 * std::exp(-std::pow((h - 300.) / 40., 2)) * std::pow(std::cos(theta / 2.), 8);
}

// Points on the surface for theta in [-100°, 100°], h in [0, 600], noise 0.07 mm, a hole.
std::vector<Eigen::Vector3f> SyntheticPoints() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> th(-100. * M_PI / 180., 100. * M_PI / 180.), hh(0., 600.);
  std::normal_distribution<double> noise(0., 0.07);
  std::vector<Eigen::Vector3f> p;
  while (p.size() < 200000) {
    const double t = th(rng), h = hh(rng);
    if (std::abs(h - 200.) < 4. && std::abs(t - 0.3) < 0.03) continue;  // a 2-cell hole
    const double r = TrueRadius(t, h) + noise(rng);
    p.emplace_back(static_cast<float>(r * std::cos(t)), static_cast<float>(h),
                   static_cast<float>(r * std::sin(t)));
  }
  return p;
}

TEST(HeightFieldMesh, FollowsTheSurfaceOnlyWhereSeen) {
  const MeshResult m =
      BuildHeightFieldMesh(SyntheticPoints(), Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  ASSERT_TRUE(m.ok) << m.message;
  double sq = 0., worst = 0.;
  for (const Eigen::Vector3f& v : m.mesh.vertices) {
    const double t = std::atan2(v.z(), v.x());
    EXPECT_LE(std::abs(t), 101. * M_PI / 180.) << "a vertex where nothing was seen";
    const double e = std::hypot(v.x(), v.z()) - TrueRadius(t, v.y());
    sq += e * e;
    worst = std::max(worst, std::abs(e));
  }
  const double rms = std::sqrt(sq / m.mesh.vertices.size());
  std::printf("%zu vertices, %zu faces, radial error RMS %.4f mm, max %.3f mm\n",
              m.mesh.vertices.size(), m.mesh.faces.size(), rms, worst);
  EXPECT_LT(rms, 0.05);
  EXPECT_LT(worst, 0.3);
  // The laser line at +X crosses the mesh; at -X nothing was seen, so no width there.
  EXPECT_FALSE(MeshWidthAlongX(m.mesh, 300.));
  // The 2-cell hole at h = 200 was filled: a face covers (theta 0.3, h 200).
  bool covered = false;
  for (const Eigen::Vector3i& f : m.mesh.faces) {
    double lo_t = 9., hi_t = -9., lo_h = 1e9, hi_h = -1e9;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& v = m.mesh.vertices[f[k]];
      lo_t = std::min<double>(lo_t, std::atan2(v.z(), v.x()));
      hi_t = std::max<double>(hi_t, std::atan2(v.z(), v.x()));
      lo_h = std::min<double>(lo_h, v.y());
      hi_h = std::max<double>(hi_h, v.y());
    }
    covered |= lo_t <= 0.3 && hi_t >= 0.3 && lo_h <= 200. && hi_h >= 200.;
  }
  EXPECT_TRUE(covered);
}

TEST(HeightFieldMesh, WidthOfAFullRing) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> th(-M_PI, M_PI), hh(100., 200.);
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < 40000; ++i) {
    const double t = th(rng), h = hh(rng);
    p.emplace_back(static_cast<float>(kR * std::cos(t)), static_cast<float>(h),
                   static_cast<float>(kR * std::sin(t)));
  }
  const MeshResult m = BuildHeightFieldMesh(p, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  ASSERT_TRUE(m.ok) << m.message;
  const auto w = MeshWidthAlongX(m.mesh, 150.);
  ASSERT_TRUE(w);
  EXPECT_NEAR(*w, 2. * kR, 0.01);  // the laser line runs through cell centres: no chord bias
}

// A 9 mm bulge of sigma 35 mm (the large-tube preset's last frame) on a noise-free ring: the
// width at the bulge's peak and on its flank against the truth. Averaging the height over 5 rows
// of 3 mm flattens the peak by about 9 mm^2 times the width's second derivative (-0.13 mm here)
// and lifts the flank; the quadratic along the height keeps the curvature.
TEST(HeightFieldMesh, KeepsTheBulgesCurvatureAlongTheHeight) {
  const auto radius = [](double h) {
    return 137. + 9. * std::exp(-0.5 * std::pow((h - 110.) / 35., 2));
  };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> th(-M_PI, M_PI), hh(0., 300.);
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < 300000; ++i) {
    const double t = th(rng), h = hh(rng), r = radius(h);
    p.emplace_back(static_cast<float>(r * std::cos(t)), static_cast<float>(h),
                   static_cast<float>(r * std::sin(t)));
  }
  HeightFieldOptions mean_only;
  mean_only.keep_height_curvature = false;
  const MeshResult kept =
      BuildHeightFieldMesh(p, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  const MeshResult flat =
      BuildHeightFieldMesh(p, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), mean_only);
  ASSERT_TRUE(kept.ok && flat.ok);

  // When written: kept -0.019 / -0.015 mm at 110 / 150 mm, the mean -0.148 / +0.167. What is
  // left is there without any smoothing too (-0.020 / -0.017 mm: the cells' own radii and the
  // interpolation between rows), not the smoothing's.
  for (double h : {110., 150.}) {
    const auto a = MeshWidthAlongX(kept.mesh, h), b = MeshWidthAlongX(flat.mesh, h);
    ASSERT_TRUE(a && b);
    const double ea = *a - 2. * radius(h), eb = *b - 2. * radius(h);
    std::printf("h %.0f: width error kept %+.4f, mean only %+.4f mm\n", h, ea, eb);
    EXPECT_LT(std::abs(ea), 0.025) << h;
    EXPECT_GT(std::abs(eb), 0.1) << h << ": the bias the quadratic removes";
  }
}

// RMS of the true surface's radial distance at the mesh's vertices (mesh in the specimen frame).
double RadialErrorRms(const MethodResult& m, const sim::Specimen& truth) {
  const Eigen::Isometry3d T_world_specimen = m.frame.T_specimen_world.inverse();
  double sq = 0.;
  for (const Eigen::Vector3f& v : m.mesh.mesh.vertices) {
    const double e = truth.Implicit(T_world_specimen * v.cast<double>());
    sq += e * e;
  }
  return std::sqrt(sq / std::max<std::size_t>(1, m.mesh.mesh.vertices.size()));
}

TEST(HeightFieldMesh, AgainstPoissonOnARenderedFrame) {
  const sim::SimRig rig(sim::Preset("default"));
  const int frame = 8;  // bulged and shifted
  const PreparedCalibration cal(sim::TrueCalibration(rig), rig.rig());
  const auto images = testing::RenderFrame(rig, frame);
  const sim::Specimen truth = rig.SpecimenAt(frame);
  std::printf(
      "| mesher | mesh s | vertices | radial RMS vs truth mm | section width error mm |\n"
      "|---|---|---|---|---|\n");
  std::map<std::string, double> rms, worst_width;
  for (const Mesher m : {Mesher::kPoisson, Mesher::kHeightField}) {
    const std::string mesher = ToString(m);
    PipelineOptions o;
    o.mesher = m;
    const FrameResult out = ProcessFrame(images, cal, rig.rig(), o);
    double mesh_s = 0.;
    for (const StageTiming& t : out.timings) {
      if (t.stage == "mesh_corrected") mesh_s = t.seconds;
    }
    rms[mesher] = RadialErrorRms(out.corrected, truth);
    std::string widths;
    for (const Section& s : out.corrected.sections) {
      ASSERT_TRUE(s.mesh_width_mm) << mesher << " " << s.height_mm << ": " << s.note;
      const double e = *s.mesh_width_mm - truth.WidthAlongX(s.height_mm);
      worst_width[mesher] = std::max(worst_width[mesher], std::abs(e));
      widths += fmt::format(" {:+.3f}", e);
    }
    std::printf("| %s | %.3f | %zu | %.4f | %s |\n", mesher.c_str(), mesh_s,
                out.corrected.mesh.mesh.vertices.size(), rms[mesher], widths.c_str());
  }
  // The accuracy bar (1 mm) for every section, and no worse than Poisson against the true surface.
  EXPECT_LT(worst_width["height_field"], 1.0);
  EXPECT_LE(rms["height_field"], rms["poisson"] * 1.05);
}

}  // namespace
}  // namespace tubescope
