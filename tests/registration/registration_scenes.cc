#include "tests/registration/registration_scenes.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/record/pose.h"
#include "registration/pcf.h"

namespace tubescope::testing {

Eigen::Vector3f Texture(const Eigen::Vector3f& p) {
  const float r = 0.5f + 0.45f * std::sin(p.x() / 9.f + 0.7f * std::cos(p.y() / 13.f));
  const float g = 0.5f + 0.45f * std::cos(p.y() / 11.f - p.z() / 17.f);
  const float b = 0.5f + 0.45f * std::sin(p.z() / 8.f + p.x() / 23.f);
  return {r, g, b};
}

TexturedCloud TexturedSolid(const Solid& s, double spacing, double sigma, double colour_sigma,
                            std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0., 1.);
  std::normal_distribution<double> n(0., 1.);
  TexturedCloud out;
  auto add = [&](const Eigen::Vector3d& p) {
    out.points.push_back((p + sigma * Eigen::Vector3d(n(rng), n(rng), n(rng))).cast<float>());
    Eigen::Vector3f c = Texture(p.cast<float>());
    for (int k = 0; k < 3; ++k) {
      c[k] = std::clamp(c[k] + static_cast<float>(colour_sigma * n(rng)), 0.f, 1.f);
    }
    out.colours.push_back(c);
  };
  if (s.kind == Solid::Kind::kBox) {
    const Eigen::Vector3d size = s.box_size_mm, h = size / 2.;
    const double areas[3] = {size.y() * size.z(), size.x() * size.z(), size.x() * size.y()};
    const double total = 2. * (areas[0] + areas[1] + areas[2]);
    const int count = static_cast<int>(total / (spacing * spacing));
    for (int i = 0; i < count; ++i) {
      double pick = u(rng) * total / 2.;
      int axis = 0;
      while (axis < 2 && pick > areas[axis]) pick -= areas[axis++];
      Eigen::Vector3d p(size.x() * (u(rng) - 0.5), size.y() * (u(rng) - 0.5),
                        size.z() * (u(rng) - 0.5));
      p[axis] = u(rng) < 0.5 ? -h[axis] : h[axis];
      add(p);
    }
    return out;
  }
  const double R = s.diameter_mm / 2., H = s.height_mm;
  const double lateral = 2. * M_PI * R * H, cap = M_PI * R * R;
  const int count = static_cast<int>((lateral + 2. * cap) / (spacing * spacing));
  for (int i = 0; i < count; ++i) {
    const double a = 2. * M_PI * u(rng);
    if (u(rng) * (lateral + 2. * cap) < lateral) {
      add({R * std::cos(a), H * (u(rng) - 0.5), R * std::sin(a)});
    } else {
      const double r = R * std::sqrt(u(rng));
      add({r * std::cos(a), u(rng) < 0.5 ? -H / 2. : H / 2., r * std::sin(a)});
    }
  }
  return out;
}

Cloud PipingDesign(int components, double spacing) {
  PcfFile pcf = ReadPcf(std::filesystem::path(TUBESCOPE_TEST_DATA_DIR) / "pcf" /
                        "revit_pcf_exporter_FVF_2016.03.03.pcf");
  pcf.components.resize(
      std::min<std::size_t>(pcf.components.size(), static_cast<std::size_t>(components)));
  const DesignCloud design = SampleDesign(pcf, {spacing});
  Cloud d(design.points.begin(), design.points.end());
  Eigen::Vector3f c = Eigen::Vector3f::Zero();
  for (const auto& p : d) c += p;
  c /= static_cast<float>(d.size());
  for (auto& p : d) p -= c;
  return d;
}

Cloud Occluded(const Cloud& design, const Eigen::Isometry3d& T_scan_design, double removed,
               double sigma, std::mt19937& rng) {
  std::normal_distribution<float> noise(0.f, static_cast<float>(sigma));
  std::vector<float> xs;
  for (const auto& p : design) xs.push_back(p.x());
  const std::size_t k = static_cast<std::size_t>(removed * static_cast<double>(xs.size()));
  std::nth_element(xs.begin(), xs.begin() + static_cast<std::ptrdiff_t>(k), xs.end());
  const float cut = k > 0 ? xs[k] : -INFINITY;
  Cloud scan;
  for (const auto& p : design) {
    if (p.x() < cut) continue;
    scan.push_back(p + Eigen::Vector3f(noise(rng), noise(rng), noise(rng)));
  }
  return Transformed(scan, T_scan_design);
}

Eigen::Isometry3d RandomMotion(double angle_deg, double translation_mm, std::mt19937& rng) {
  std::normal_distribution<double> n(0., 1.);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle_deg * M_PI / 180., axis).toRotationMatrix();
  T.translation() = translation_mm * dir;
  return T;
}

namespace {

// Outward normal of the box face a surface point lies on.
Eigen::Vector3d BoxNormal(const Eigen::Vector3d& p, const Eigen::Vector3d& half) {
  Eigen::Index axis = 0;
  (p.cwiseAbs() - half).maxCoeff(&axis);
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[axis] = p[axis] > 0. ? 1. : -1.;
  return n;
}

}  // namespace

LoopScene MakeLoopScene(const LoopSceneOptions& o) {
  std::mt19937 rng(o.seed);
  Solid box;
  box.box_size_mm = {150., 100., 60.};
  const Cloud surface = SampleSolid(box, 2.5);
  const int n = o.views;
  // Cameras on a circle of 700 mm, 250 mm above the box centre, looking at it (z forward).
  LoopScene scene;
  std::vector<std::vector<int>> seen(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) {
    const double a = 2. * M_PI * v / n;
    const Eigen::Vector3d cam(700. * std::cos(a), 250., 700. * std::sin(a));
    const Eigen::Vector3d z = (-cam).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear().col(0) = x;
    T.linear().col(1) = z.cross(x);
    T.linear().col(2) = z;
    T.translation() = cam;
    scene.truth.push_back(T);
    for (int i = 0; i < static_cast<int>(surface.size()); ++i) {
      const Eigen::Vector3d p = surface[i].cast<double>();
      if (BoxNormal(p, box.box_size_mm / 2.).dot((cam - p).normalized()) > 0.2) {
        seen[v].push_back(i);
      }
    }
  }
  // Each view's points in its own frame, measured with noise.
  std::normal_distribution<double> noise(0., o.point_sigma_mm);
  std::vector<std::vector<int>> local_index(static_cast<std::size_t>(n),
                                            std::vector<int>(surface.size(), -1));
  for (int v = 0; v < n; ++v) {
    Cloud c;
    const Eigen::Isometry3d inv = scene.truth[v].inverse();
    for (int i : seen[v]) {
      const Eigen::Vector3d p =
          surface[i].cast<double>() + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      local_index[v][i] = static_cast<int>(c.size());
      c.push_back((inv * p).cast<float>());
    }
    scene.views.views.push_back(std::move(c));
  }
  // Matches: a random subset of the points both views see (ideal feature matches).
  for (int v = 0; v < n; ++v) {
    const int w = (v + 1) % n;
    ViewLink link{v, w, {}};
    std::vector<int> both;
    for (int i : seen[v]) {
      if (local_index[w][i] >= 0) both.push_back(i);
    }
    std::shuffle(both.begin(), both.end(), rng);
    both.resize(std::min<std::size_t>(both.size(), static_cast<std::size_t>(o.keypoints)));
    for (int i : both) link.matches.emplace_back(local_index[v][i], local_index[w][i]);
    scene.views.links.push_back(std::move(link));
  }
  // Estimated poses: the truth moved by the injected noise (about the object's centre).
  Eigen::Isometry3d accumulated = Eigen::Isometry3d::Identity();
  for (int v = 0; v < n; ++v) {
    Eigen::Isometry3d N = Eigen::Isometry3d::Identity();
    if (v > 0) {
      const double scale = o.drift ? 1. / std::sqrt(static_cast<double>(n - 1)) : 1.;
      N = RandomMotion(o.noise_angle_deg * scale, o.noise_translation_mm * scale, rng);
      if (o.drift) N = accumulated = N * accumulated;
    }
    scene.views.T_global_view.push_back(N * scene.truth[v]);
  }
  return scene;
}

void LoopError(const std::vector<Eigen::Isometry3d>& est,
               const std::vector<Eigen::Isometry3d>& truth, double* angle_deg, double* mm) {
  *angle_deg = *mm = 0.;
  const std::size_t n = truth.size();
  for (std::size_t v = 1; v < n; ++v) {
    double a = 0., t = 0.;
    {
      const PoseDelta delta = PoseDifference(est[v].inverse(), truth[v].inverse());
      a = delta.degrees;
      t = delta.millimetres;
    }
    *angle_deg += a / static_cast<double>(n - 1);
    *mm += t / static_cast<double>(n - 1);
  }
}

}  // namespace tubescope::testing
