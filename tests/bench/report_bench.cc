// `tubescope report` on a long test: a synthetic processed record of N frames (default 100;
// meshes of a Poisson mesh's size, ~23k vertices, with a growing bulge; tests/reports/
// synthetic_record.h), then the full report, with the frame sequence and its GIF / MP4 unless
// --no-sequence. Prints a table; the bar is 2 minutes for 100 frames.
// Run (needs X): xvfb-run -a build/tests/bench/tubescope_report_bench [--frames N]
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "reports/deformation_render.h"
#include "reports/frame_meshes.h"
#include "reports/html_report.h"
#include "tests/reports/synthetic_record.h"

namespace {
double Since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace tubescope;
  CLI::App app("Report speed on a synthetic N-frame record");
  int frames = 100;
  bool no_sequence = false;
  std::string dir = (fs::temp_directory_path() / "tubescope_report_bench").string();
  app.add_option("--frames", frames, "Frames in the record");
  app.add_flag("--no-sequence", no_sequence, "Leave out the per-frame sequence and animation");
  app.add_option("--dir", dir, "Work folder (replaced)");
  CLI11_PARSE(app, argc, argv);

  fs::remove_all(dir);
  fs::create_directories(dir);
  auto t = std::chrono::steady_clock::now();
  testing::SyntheticRecordOptions so;
  so.frames = frames;
  const fs::path rec = testing::MakeSyntheticRecord(fs::path(dir) / "rec", so);
  const double make_s = Since(t);
  const TestRecord record = TestRecord::Open(rec);
  auto store = Database::Open(record.database_path());

  const FrameMeshes meshes(record, *store);
  const TriangleMesh mesh = meshes.Load(meshes.frames().size() - 1);
  DeformationRenderOptions dro;
  dro.width = dro.height = 360;
  t = std::chrono::steady_clock::now();
  (void)RenderDeformationSheet(mesh, dro);
  const double sheet_s = Since(t);

  ReportOptions o;
  o.sequence = !no_sequence;
  t = std::chrono::steady_clock::now();
  const ReportResult r = WriteReport(record, *store, o);
  const double report_s = Since(t);

  std::printf("\n| item | value |\n|---|---|\n");
  std::printf("| frames | %d (mesh %zu vertices, %zu faces) |\n", frames, mesh.vertices.size(),
              mesh.faces.size());
  std::printf("| make synthetic record (not part of the report) | %.1f s |\n", make_s);
  std::printf("| five-view deformation sheet, one frame | %.2f s |\n", sheet_s);
  std::printf("| report%s | %.1f s (%.2f s per frame) |\n",
              o.sequence ? " incl. sequence + animation" : "", report_s, report_s / frames);
  std::printf("| images written | %d (+ %d sequence frames; %s) |\n", r.images, r.sequence_frames,
              r.animation_note.c_str());
  std::printf("| bar: 100 frames <= 120 s | %s |\n",
              frames >= 100 ? (report_s <= 120. ? "met" : "MISSED") : "n/a (fewer frames)");
  return 0;
}
