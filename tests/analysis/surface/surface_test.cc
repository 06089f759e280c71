// The surface stages on synthetic geometry with exact answers: mesh sections, the specimen
// frame, Poisson of a noisy cylinder and the PLY round trip, floating fragments.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/surface/sections.h"
#include "analysis/surface/specimen_frame.h"
#include "analysis/surface/surface_mesh.h"
#include "core/util/error.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

// A closed elliptic tube along Y: semi-axes a (X) and b (Z), heights 0..H, n segments around.
TriangleMesh EllipticTube(double a, double b, double H, int n, int rings) {
  TriangleMesh m;
  for (int r = 0; r <= rings; ++r) {
    for (int i = 0; i < n; ++i) {
      const double t = 2. * M_PI * (i + 0.5 * (r % 2)) / n;
      m.vertices.emplace_back(a * std::cos(t), H * r / rings, b * std::sin(t));
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int i = 0; i < n; ++i) {
      const int a0 = r * n + i, a1 = r * n + (i + 1) % n, b0 = a0 + n, b1 = a1 + n;
      m.faces.emplace_back(a0, a1, b0);
      m.faces.emplace_back(a1, b1, b0);
    }
  }
  return m;
}

TEST(Sections, MeshWidthIsTheWidthAlongTheLaserLine) {
  const TriangleMesh m = EllipticTube(103., 99., 600., 720, 60);
  const auto w = MeshWidthAlongX(m, 333.);
  ASSERT_TRUE(w);
  EXPECT_NEAR(*w, 206., 0.01);             // the X semi-axis, not the mean diameter
  EXPECT_FALSE(MeshWidthAlongX(m, 700.));  // above the mesh
}

TEST(Sections, MeshWidthNeedsBothSides) {
  TriangleMesh m = EllipticTube(100., 100., 600., 360, 30);
  std::erase_if(m.faces, [&](const Eigen::Vector3i& f) { return m.vertices[f[0]].x() < 0.f; });
  EXPECT_FALSE(MeshWidthAlongX(m, 300.));
}

TEST(SpecimenFrame, AxesFollowTheConvention) {
  CylinderFit fit;
  fit.axis = Eigen::Vector3d(0.01, 1., 0.).normalized();  // fitted direction points down
  fit.point = Eigen::Vector3d(5., -300., 40.);
  Specimen s;
  s.up_world = {0., -1., 0.};
  s.base_point_world = {0., 0., 0.};
  Lasers l;
  l.axis_world = {1., 0., 0.};
  const SpecimenFrame f = MakeSpecimenFrame(fit, s, l);
  EXPECT_GT(f.y_world.dot(s.up_world), 0.99);  // Y points up (world -y) though the fit did not
  EXPECT_NEAR(f.x_world.dot(f.y_world), 0., 1e-12);
  EXPECT_GT(f.x_world.x(), 0.99);
  EXPECT_NEAR(f.z_world.dot(f.x_world.cross(f.y_world)), 1., 1e-12);
  // The origin is on the axis, on the base plane; heights are distances above it.
  EXPECT_NEAR((f.origin_world - s.base_point_world).dot(f.y_world), 0., 1e-9);
  EXPECT_NEAR((f.origin_world - fit.point).cross(f.y_world).norm(), 0., 1e-9);
  EXPECT_NEAR(f.Height(fit.point), 300., 0.1);
  EXPECT_NEAR(f.ToSpecimen(f.origin_world + 2. * f.x_world).x(), 2., 1e-9);
  Lasers along;
  along.axis_world = {0., 1., 0.};
  EXPECT_THROW(MakeSpecimenFrame(fit, s, along), Error);
}

TEST(SurfaceMesh, PoissonOfANoisyCylinderAndPlyRoundTrip) {
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0., 0.2);
  std::uniform_real_distribution<double> u(0., 1.);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 60000; ++i) {
    const double t = -0.3 * M_PI + 1.6 * M_PI * u(rng);  // 288 degrees, open at -Z
    const double r = 100. + noise(rng);
    pts.emplace_back(r * std::cos(t), 600. * u(rng), r * std::sin(t));
  }
  MeshResult m = BuildSurfaceMesh(pts, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  ASSERT_TRUE(m.ok) << m.message;
  EXPECT_LT(m.mesh.faces.size(), m.faces_before_trim);  // Poisson's closing of the back trimmed
  SetRadialDeviation(m.mesh, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), 100.);
  std::vector<float> dev;
  for (std::size_t i = 0; i < m.mesh.vertices.size(); ++i) {
    const float y = m.mesh.vertices[i].y();
    if (y > 50.f && y < 550.f) dev.push_back(std::abs(m.mesh.deviation_mm[i]));
  }
  std::sort(dev.begin(), dev.end());
  EXPECT_LT(dev[dev.size() / 2], 0.2);
  const auto w = MeshWidthAlongX(m.mesh, 300.);
  ASSERT_TRUE(w);
  EXPECT_NEAR(*w, 200., 0.3);

  testing::TempDir dir;
  SavePly(m.mesh, dir / "m.ply", "test");
  const TriangleMesh back = LoadPly(dir / "m.ply");
  EXPECT_EQ(back.faces, m.mesh.faces);
  EXPECT_EQ(back.vertices, m.mesh.vertices);
  EXPECT_EQ(back.deviation_mm, m.mesh.deviation_mm);
  testing::WriteFile(dir / "bad.ply", "ply\nformat ascii 1.0\nend_header\n");
  EXPECT_THROW(LoadPly(dir / "bad.ply"), InputError);
}

TEST(SurfaceMesh, FloatingFragmentsAreRemoved) {
  // A noisy cylinder plus a detached patch 40 mm outside it (as a stereo streak at a
  // silhouette leaves): Poisson meshes the patch too; the fragment filter drops it.
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0., 0.2);
  std::uniform_real_distribution<double> u(0., 1.);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 60000; ++i) {
    const double t = -0.3 * M_PI + 1.6 * M_PI * u(rng);
    const double r = 100. + noise(rng);
    pts.emplace_back(r * std::cos(t), 600. * u(rng), r * std::sin(t));
  }
  for (int i = 0; i < 1500; ++i) {  // 30 x 30 mm patch at radius 140, angle 90°
    pts.emplace_back(30. * u(rng) - 15., 300. + 30. * u(rng), 140. + noise(rng));
  }
  auto far_faces = [](const TriangleMesh& m) {
    int n = 0;
    for (const auto& f : m.faces)
      n += std::hypot(m.vertices[f[0]].x(), m.vertices[f[0]].z()) > 125.;
    return n;
  };
  MeshOptions keep;
  keep.min_fragment_fraction = 0.;
  const MeshResult with =
      BuildSurfaceMesh(pts, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), keep);
  ASSERT_TRUE(with.ok) << with.message;
  const MeshResult without =
      BuildSurfaceMesh(pts, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  ASSERT_TRUE(without.ok) << without.message;
  std::printf("faces > 125 mm from the axis: %d unfiltered, %d filtered (%zu pieces removed)\n",
              far_faces(with.mesh), far_faces(without.mesh), without.fragments_removed);
  EXPECT_GT(far_faces(with.mesh), 20);
  EXPECT_EQ(far_faces(without.mesh), 0);
  EXPECT_GE(without.fragments_removed, 1u);
  EXPECT_GT(without.mesh.faces.size(), with.mesh.faces.size() * 9 / 10);  // the tube stays

  // Directly: two separate strips, the small one goes, vertices and deviations compacted.
  TriangleMesh m;
  for (int i = 0; i < 40; ++i) {
    m.vertices.emplace_back(static_cast<float>(i), 0.f, 0.f);
    m.vertices.emplace_back(static_cast<float>(i), 1.f, 0.f);
  }
  for (int i = 0; i + 1 < 40; ++i) {
    m.faces.emplace_back(2 * i, 2 * i + 1, 2 * i + 2);
    m.faces.emplace_back(2 * i + 1, 2 * i + 3, 2 * i + 2);
  }
  const int base = static_cast<int>(m.vertices.size());
  for (int i = 0; i < 3; ++i) m.vertices.emplace_back(100.f + static_cast<float>(i), 5.f, 0.f);
  m.faces.emplace_back(base, base + 1, base + 2);
  m.deviation_mm.assign(m.vertices.size(), 1.f);
  m.deviation_mm[static_cast<std::size_t>(base)] = 9.f;
  const auto [pieces, faces] = RemoveSmallFragments(m, 0.05);
  EXPECT_EQ(pieces, 1u);
  EXPECT_EQ(faces, 1u);
  EXPECT_EQ(m.faces.size(), 78u);
  EXPECT_EQ(m.vertices.size(), 80u);
  EXPECT_EQ(m.deviation_mm.size(), 80u);
  EXPECT_EQ(*std::max_element(m.deviation_mm.begin(), m.deviation_mm.end()), 1.f);
}

}  // namespace
}  // namespace tubescope
