// The rig description (rig.yaml of a test record): cameras, stereo pairs, boards,
// specimen and lasers. Loaded with cv::FileStorage and validated completely.
#pragma once

#include <Eigen/Core>

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/util/options.h"

namespace tubescope {

enum class Side { kLeft, kRight };
// kDualCircles: seed 001's fiducial board, two asymmetric circle grids side by side, the first
// white discs on a black plate, the second black discs on white; either one alone gives the
// board's pose (core/record/board_layout.h has the geometry).
enum class BoardType { kChessboard, kCirclesAsymmetric, kDualCircles };
constexpr std::array<NamedValue<BoardType>, 3> Names(BoardType) {
  return {{{BoardType::kChessboard, "chessboard"},
           {BoardType::kCirclesAsymmetric, "circles_asymmetric"},
           {BoardType::kDualCircles, "dual_circles"}}};
}

std::string ToString(Side side);

struct Board {
  BoardType type = BoardType::kChessboard;
  int cols = 9;  // inner corners (chessboard) or circles per row
  int rows = 6;
  double square_mm = 25.;  // square size, or circle spacing
  double gap_mm = 0.;      // dual_circles: extra space between the two patterns (0 = square_mm)
  // Circle boards: the discs' diameter (0 = not given). Known, calibration corrects each
  // detected centre for perspective (a disc's image is an ellipse whose centre is not the image
  // of the disc's centre; docs/calibration.md).
  double circle_diameter_mm = 0.;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("type", s.type);
    v("cols", s.cols);
    v("rows", s.rows);
    v("square_mm", s.square_mm);
    v("gap_mm", s.gap_mm);
    v("circle_diameter_mm", s.circle_diameter_mm);
  }
};

struct Camera {
  std::string id;    // e.g. "cam0"; used in file names
  std::string pair;  // stereo pair id, e.g. "A"
  Side side = Side::kLeft;
  std::string serial;  // GigE Vision serial number (may be empty for replayed records)
};

struct StereoPair {
  std::string id;
  int left = -1;  // index into Rig::cameras
  int right = -1;
};

struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  bool Contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

struct Specimen {
  double nominal_diameter_mm = 0.;
  Eigen::Vector3d up_world{0., -1., 0.};  // unit, base to top (approximate)
  Eigen::Vector3d base_point_world = Eigen::Vector3d::Zero();
  std::vector<double> sections_mm;  // heights above the base plane
  Box roi_world;                    // pass-through box
  std::optional<double> height_mm;  // optional extension key `specimen.height_mm`
};

struct Lasers {
  Eigen::Vector3d axis_world{1., 0., 0.};  // unit
};

// rig.yaml `acquisition:` (live capture through GigE Vision; docs/acquisition.md). Every key
// is optional; the camera keeps its own value for a feature that is not given.
struct Acquisition {
  double interval_s = 60.;
  std::string pixel_format = "Mono8";
  std::optional<double> exposure_us, gain_db;
  std::string trigger = "software";        // software | hardware
  std::string trigger_line = "Line1";      // the external line (trigger: hardware)
  std::optional<int> width, height;        // sensor region; default: the camera's
  std::optional<int> packet_size;          // GVSP packet size in bytes; default: negotiated
  std::optional<int> socket_buffer_bytes;  // receive buffer; default: Aravis' automatic size
  // A frame still missing packets is given up after this long without one (GVSP frame
  // retention, ms); resends need it to arrive. Default: Aravis' 100 ms.
  std::optional<int> frame_retention_ms;
  double timeout_s = 5.;  // wait for each camera's buffer after the trigger
  // Shots whose buffers' host arrival times spread more are flagged (not dropped). Arrival,
  // not exposure: four 1.9 MB images share one GigE link, so ~60 ms spread is normal.
  double skew_tolerance_ms = 100.;
};

// rig.yaml `drift:` (optional, docs/record-format.md): when the live path raises an alarm about
// a pair's stagger shift.
struct Drift {
  // A pair moved more than this since calibration (|shift|), or its shift changed by more
  // than this from the previous measured shot.
  double alarm_mm = 1.;
};

struct Rig {
  std::string units = "mm";
  std::vector<Camera> cameras;    // in file order; cameras[0] defines the world origin
  std::vector<StereoPair> pairs;  // derived, in order of first appearance
  Board board;
  Board world_board;  // defaults to `board` when the key is absent
  bool world_board_given = false;
  Specimen specimen;
  Lasers lasers;
  Acquisition acquisition;
  Drift drift;
  // rig.yaml `gauges:` and `extensometers:` (optional, docs/tracking.md): the virtual strain
  // gauges ("NAME:HEIGHT_MM:ANGLE_DEG:hoop|axial:LENGTH_MM") and extensometers
  // ("NAME:HEIGHT1_MM:ANGLE1_DEG:HEIGHT2_MM:ANGLE2_DEG") read off the fields, as written; the
  // fields' stage checks their parts.
  std::vector<std::string> gauges, extensometers;

  // Loads and validates; throws InputError naming the file and key on any problem.
  static Rig Load(const std::filesystem::path& file);
  // Same, from YAML text; `name` is used in error messages.
  static Rig Parse(const std::string& yaml, const std::filesystem::path& name);
  // Writes the rig in the spec's format (round-trips through Load).
  void Save(const std::filesystem::path& file) const;

  // Throws InputError (naming `file`) if anything is inconsistent.
  void Validate(const std::filesystem::path& file) const;

  int CameraIndex(const std::string& id) const;  // -1 if unknown
  const StereoPair* Pair(const std::string& id) const;
};

}  // namespace tubescope
