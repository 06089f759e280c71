#include <CLI/CLI.hpp>

#include <cstdio>
#include <map>

#include "analysis/results/field_store.h"
#include "app/commands.h"
#include "app/measurement_inputs.h"
#include "app/progress_bar.h"
#include "core/database/database.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "reports/html_report.h"
#include "reports/radial_map_render.h"
#include "reports/viewer.h"

namespace tubescope::app {
namespace {

const std::map<std::string, DeviationReference> kReferences = {
    {"first-frame", DeviationReference::kFirstFrame}, {"nominal", DeviationReference::kNominal}};

std::unique_ptr<Database> OpenProcessedStore(const TestRecord& record, const std::string& dir) {
  if (!Database::Inspect(record.database_path()).exists) {
    throw Error(record.database_path().string() + ": no database; run `tubescope process " + dir +
                "` first");
  }
  return Database::Open(record.database_path());
}

}  // namespace

void RegisterReport(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "report",
      "Write the HTML report of a processed record: rig and calibration summary, metrics "
      "against the laser (table and per-section bars), diameter/stagger/bulge/processing-time "
      "charts (PNG + SVG), deformation renderings, failed frames, provenance (docs/reports.md)");
  cmd->footer("Needs an X display for the renderings (e.g. run under xvfb-run).");
  struct Args {
    std::string record, results, out, reference = "first-frame", stationary;
    bool sequence = false, no_svg = false;
    std::vector<int> frames;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("record", a->record, "Test record folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--results", a->results, "Results folder used instead of <record>/results");
  cmd->add_option("--out", a->out, "Report folder (default <results>/report)");
  cmd->add_option("--reference", a->reference,
                  "Deviation reference: first-frame (the first frame's fitted cylinder) or "
                  "nominal (the rig's nominal diameter)")
      ->check(CLI::IsMember({"first-frame", "nominal"}));
  cmd->add_option("--frames", a->frames,
                  "Frames rendered in detail (default: the first and the last done)")
      ->delimiter(',');
  cmd->add_flag("--sequence", a->sequence,
                "Also render every frame into sequence/ (PNG) and, with ffmpeg installed, "
                "deformation.gif / .mp4");
  cmd->add_flag("--no-svg", a->no_svg, "Charts as PNG only");
  cmd->add_option("--stationary", a->stationary,
                  "A:B, stationary shots taken before loading (each with a field): the "
                  "measurement report's noise floor");
  cmd->callback([&action, a] {
    action = [a] {
      const TestRecord record = TestRecord::Open(a->record, a->results);
      auto store = OpenProcessedStore(record, a->record);
      ReportOptions o;
      o.out_dir = a->out;
      o.reference = kReferences.at(a->reference);
      o.sequence = a->sequence;
      o.svg = !a->no_svg;
      o.frames = a->frames;
      o.measurement = MeasurementInputsIfAny(record, *store, a->stationary);
      const ReportResult r = WriteReport(record, *store, o, MakeProgressBar());
      std::printf("wrote %s (%d images, %d frames done)\n", r.html.c_str(), r.images,
                  r.frames_done);
      if (a->sequence) {
        std::printf("sequence: %d frames; %s\n", r.sequence_frames, r.animation_note.c_str());
      }
      return 0;
    };
  });
}

void RegisterView(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "view",
      "Interactive 3D view of a processed record's meshes coloured by radial deviation (or, "
      "keys d h a u, by hoop strain, axial strain or radial displacement from the fields): "
      "drag to rotate, wheel to zoom, click to read height/angle/deviation and the colour's "
      "value, Left/Right (or p/n, the slider) to step frames, f b l r o for views, q to quit");
  cmd->footer(
      "Needs an X display. --screenshot renders (after --keys) into a PNG and exits without "
      "waiting for the user (scripts, tests).");
  struct Args {
    std::string record, results, reference = "first-frame", screenshot, keys;
    std::string colour = "deviation";
    int frame = -1;
    double range = 0.;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("record", a->record, "Test record folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--results", a->results, "Results folder used instead of <record>/results");
  cmd->add_option("--frame", a->frame, "Frame to show first (default: the first done)");
  cmd->add_option("--reference", a->reference, "Deviation reference: first-frame or nominal")
      ->check(CLI::IsMember({"first-frame", "nominal"}));
  cmd->add_option("--range", a->range, "Deviation colour range ± mm (default from the last frame)");
  cmd->add_option("--colour", a->colour,
                  "Colour by: deviation, hoop (strain), axial (strain) or displacement (radial; "
                  "the last three from the fields `process` makes)")
      ->check(CLI::IsMember({"deviation", "hoop", "axial", "displacement"}))
      ->capture_default_str();
  cmd->add_option("--keys", a->keys, "Comma-separated keys to press first, e.g. Right,Right,f");
  cmd->add_option("--screenshot", a->screenshot, "Write the window to this PNG and exit");
  cmd->callback([&action, a] {
    action = [a] {
      const TestRecord record = TestRecord::Open(a->record, a->results);
      auto store = OpenProcessedStore(record, a->record);
      const FrameMeshes meshes(record, *store, kReferences.at(a->reference));
      if (meshes.empty()) {
        throw Error(a->record + ": no processed frame has a mesh; run `tubescope process " +
                    a->record + "` first");
      }
      std::size_t start = 0;
      if (a->frame >= 0) {
        const auto i = meshes.Find(a->frame);
        if (!i) {
          throw Error(a->record + ": frame " + std::to_string(a->frame) +
                      " has no mesh (not processed, or failed); first done frame is " +
                      std::to_string(meshes.frames().front().frame));
        }
        start = *i;
      }
      ViewerOptions vo;
      vo.range_mm = a->range;
      vo.sections_mm = record.rig().specimen.sections_mm;
      vo.quantity = *ParseMeshQuantity(a->colour);
      std::map<int, std::filesystem::path> fields;
      for (const FieldFrameRow& f : FieldStore(*store).Frames()) {
        fields[f.frame] = record.ResultPath(f.path);
      }
      Viewer viewer(meshes, start, vo, std::move(fields));
      std::string keys = a->keys;
      for (std::size_t p = 0; !keys.empty() && p != std::string::npos;) {
        const std::size_t q = keys.find(',', p);
        const std::string key = keys.substr(p, q == std::string::npos ? q : q - p);
        if (!key.empty() && !viewer.PressKey(key)) return 0;
        p = q == std::string::npos ? q : q + 1;
      }
      if (!a->screenshot.empty()) {
        WritePng(a->screenshot, viewer.Capture());
        std::printf("wrote %s (frame %d)\n", a->screenshot.c_str(),
                    meshes.frames()[viewer.current()].frame);
        return 0;
      }
      viewer.Run();
      return 0;
    };
  });
}

}  // namespace tubescope::app
