#include "app/summary_format.h"

#include "core/util/version.h"

#include <fmt/core.h>

namespace tubescope::app {
namespace {

std::string Vec(const Eigen::Vector3d& v) {
  return fmt::format("[{:g}, {:g}, {:g}]", v.x(), v.y(), v.z());
}

std::string BoardText(const Board& b) {
  return fmt::format("{} {}x{}, {:g} mm", ToString(b.type), b.cols, b.rows, b.square_mm);
}

std::string List(const std::vector<int>& v, std::size_t max = 10) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < max; ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  if (v.size() > max) s += fmt::format(", ... ({} in all)", v.size());
  return s;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

}  // namespace

std::string FormatSummary(const Rig& rig, const RecordSummary& s) {
  std::string out;
  auto line = [&](const std::string& text) { out += text + "\n"; };
  line("Record     " + s.root.string());
  line(fmt::format("Cameras    {} in {} stereo pairs", rig.cameras.size(), rig.pairs.size()));
  for (const Camera& c : rig.cameras) {
    line(fmt::format("  {:<8} pair {:<4} {:<5} serial {}", c.id, c.pair, ToString(c.side),
                     c.serial.empty() ? "-" : c.serial));
  }
  line("Board      " + BoardText(rig.board));
  line("World      " + BoardText(rig.world_board) +
       (rig.world_board_given ? "" : " (same as board)"));
  const Specimen& sp = rig.specimen;
  std::string sections;
  for (double h : sp.sections_mm)
    sections += (sections.empty() ? "" : ", ") + fmt::format("{:g}", h);
  line(fmt::format("Specimen   nominal diameter {:g} mm, sections at {} mm", sp.nominal_diameter_mm,
                   sections));
  line("           up " + Vec(sp.up_world) + ", base point " + Vec(sp.base_point_world) + ", ROI " +
       Vec(sp.roi_world.min) + " .. " + Vec(sp.roi_world.max));
  line("Lasers     axis " + Vec(rig.lasers.axis_world));
  line("Calibration views");
  for (const PairSummary& p : s.pairs) {
    line(fmt::format(
        "  pair {:<4} ({} + {}): {} complete stereo views{}", p.id, p.left, p.right,
        p.views_complete,
        p.views_incomplete ? fmt::format(", {} with a missing image", p.views_incomplete) : ""));
  }
  line(fmt::format("  world: {} of {} cameras{}", s.world_present.size(),
                   s.world_present.size() + s.world_missing.size(),
                   s.world_missing.empty() ? "" : " (missing: " + Join(s.world_missing) + ")"));
  line(fmt::format("Frames     {} in index.csv, {} with every camera's image", s.frames_indexed,
                   s.frames_complete));
  if (!s.frames_missing_images.empty()) {
    line("           missing images in frames " + List(s.frames_missing_images));
  }
  if (!s.unindexed_frame_dirs.empty()) {
    line("           folders not in index.csv: " + List(s.unindexed_frame_dirs));
  }
  line(s.laser_readings ? fmt::format("Laser      {} readings", *s.laser_readings)
                        : std::string("Laser      no reference/laser.csv"));
  line(std::string("Results    calibration.yaml ") + (s.calibration_yaml ? "present" : "absent"));
  const DatabaseStatus& db = s.database;
  if (!db.exists) {
    line("Database   none yet (results/tubescope.db is created by the first run)");
  } else if (db.newer()) {
    line(fmt::format(
        "Database   schema v{}, written by a newer TubeScope{} than this one ({}, schema v{}): "
        "it only reads what it knows of it; `process` and the other commands that write refuse "
        "it (use that TubeScope or a later one); integrity {}",
        db.schema_version, db.written_by.empty() ? "" : " (" + db.written_by + ")",
        SoftwareVersion(), db.latest_schema_version, db.integrity));
  } else {
    line(fmt::format(
        "Database   schema v{}{}, integrity {}", db.schema_version,
        db.schema_version < db.latest_schema_version
            ? fmt::format(" (v{} after the next run migrates it)", db.latest_schema_version)
            : "",
        db.integrity));
    line(
        fmt::format("           frames: {} done, {} failed, {} pending; {} measurements, {} runs, "
                    "{} calibrations",
                    db.frames.done, db.frames.failed, db.frames.pending, db.measurements, db.runs,
                    db.calibrations));
    if (db.retry_failures > 0) {
      line(
          fmt::format("           {} done frames kept their result after a later attempt "
                      "failed (`tubescope report` lists why)",
                      db.retry_failures));
    }
  }
  return out;
}

}  // namespace tubescope::app
