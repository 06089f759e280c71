#include "tests/reports/synthetic_record.h"

#include <cmath>

#include <fmt/core.h>

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "tests/testing/temp_dir.h"

namespace tubescope::testing {
namespace fs = std::filesystem;

TriangleMesh BulgedCylinderMesh(double radius, double amp, double bulge_h, double bulge_deg, int n,
                                int rings, double length_mm, double sigma_h, double sigma_deg) {
  TriangleMesh m;
  for (int r = 0; r <= rings; ++r) {
    for (int i = 0; i < n; ++i) {
      const double t = 2. * M_PI * i / n, h = length_mm * r / rings;
      const double da = std::remainder(t * 180. / M_PI - bulge_deg, 360.);
      const double dev =
          amp * std::exp(-0.5 * ((h - bulge_h) / sigma_h) * ((h - bulge_h) / sigma_h) -
                         0.5 * (da / sigma_deg) * (da / sigma_deg));
      m.vertices.emplace_back((radius + dev) * std::cos(t), h, (radius + dev) * std::sin(t));
      m.deviation_mm.push_back(static_cast<float>(dev));
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int i = 0; i < n; ++i) {
      const int a = r * n + i, b = r * n + (i + 1) % n;
      m.faces.emplace_back(a, b, a + n);
      m.faces.emplace_back(b, b + n, a + n);
    }
  }
  return m;
}

fs::path MakeSyntheticRecord(const fs::path& dir, const SyntheticRecordOptions& o) {
  CopyTree(fs::path(TUBESCOPE_TEST_DATA_DIR) / "record-minimal", dir);
  const TestRecord record = TestRecord::Open(dir);
  record.PrepareResults();
  auto store = Database::Open(record.database_path());
  std::vector<std::pair<int, double>> stamps;
  for (int f = 0; f < o.frames; ++f) stamps.emplace_back(f, 60. * f);
  RunStore(*store).RegisterFrames(stamps);
  const auto run = RunStore(*store).BeginRun({"process", "synthetic", "{}"});
  const double radius = 101.5;
  for (int f = 0; f < o.frames; ++f) {
    const double amp = o.frames > 1 ? o.final_bulge_mm * f / (o.frames - 1) : o.final_bulge_mm;
    const TriangleMesh mesh = BulgedCylinderMesh(radius, amp, o.bulge_height_mm, o.bulge_angle_deg,
                                                 o.mesh_columns, o.mesh_rows);
    const std::string rel = fmt::format("meshes/{:06d}.ply", f);
    SavePly(mesh, record.ResultPath(rel), "synthetic");
    FrameRows r;
    r.frame = f;
    r.run_id = run;
    for (double h : {150., 450.}) {
      const double d = 2. * radius + (h == 150. ? 0.1 * amp : 0.);
      r.measurements.push_back({f, h, d, Method::kCorrected, Estimator::kMesh, {}});
      if (f == o.frames - 1 && h == 150.) r.measurements.back().flag = o.weak_flag;
      r.measurements.push_back({f, h, d - 0.05, Method::kCorrected, Estimator::kFit, {}});
      r.measurements.push_back(
          {f, h, d - (f >= o.frames / 2 ? 3. : 0.), Method::kUncorrected, Estimator::kFit, {}});
    }
    r.artifacts.push_back({"mesh", rel, static_cast<std::int64_t>(mesh.vertices.size()),
                           static_cast<std::int64_t>(mesh.faces.size())});
    r.stagger = {
        {"B", "A", f >= o.frames / 2 ? 3.2 : 0., f >= o.frames / 2 ? -2.4 : 0., 0.2, 0.15, 60}};
    CylinderRow c;
    c.method = Method::kCorrected;
    c.axis[0] = 0.;
    c.axis[1] = -1.;  // rig.yaml: up_world (0, -1, 0)
    c.axis[2] = 0.;
    c.radius_mm = radius;
    c.rms_mm = 0.1;
    c.points = 12000;
    r.cylinders.push_back(c);
    c.method = Method::kUncorrected;
    r.cylinders.push_back(c);
    r.timings = {{"load_images", 0.09},    {"stereo_and_filters", 1.1 + 0.01 * f},
                 {"stagger", 0.36},        {"cylinder_corrected", 0.16},
                 {"mesh_corrected", 0.95}, {"frame_total", 2.9}};
    ResultStore(*store).CommitFrame(r);
  }
  RunStore(*store).FinishRun(run, RunStatus::kFinished);
  return dir;
}

}  // namespace tubescope::testing
