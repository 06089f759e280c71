// Piping Component Files (ISOGEN PCF text format; seed 000): the components of a piping
// design with their end, centre and branch points and bores, and the design cloud sampled on
// their surfaces for registration against a scan.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>
#include "core/util/options.h"

namespace tubescope {

// Limits a PCF must keep (beyond them the file is damaged): bores up to 100 m, design clouds up
// to 50 million points.
inline constexpr double kMaxBoreMm = 100000.;
inline constexpr std::size_t kMaxDesignPoints = 50'000'000;

struct PcfPoint {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // mm
  double bore_mm = 0.;
};

enum class PcfKind {
  kPipe,
  kElbow,
  kTee,
  kFlange,
  kReducerConcentric,
  kReducerEccentric,
  kValve,
  kSupport,
  kOtherKnown  // a component PCF defines that we parse but do not sample (OLET, CAP, ...)
};

struct PcfComponent {
  std::string type;  // the PCF keyword, e.g. "ELBOW", "BEND", "FLANGE-BLIND"
  PcfKind kind = PcfKind::kOtherKnown;
  int line = 0;  // of the keyword
  std::vector<PcfPoint> end_points;
  std::optional<Eigen::Vector3d> centre;
  std::optional<PcfPoint> branch1, co_ords;
  std::map<std::string, std::string> attributes;  // other indented lines: key -> rest
};

struct PcfSkipped {
  std::string type;
  int line = 0;
};

struct PcfFile {
  std::string units_bore = "MM", units_coords = "MM";
  std::string pipeline_reference;
  std::vector<PcfComponent> components;       // in file order
  std::vector<PcfSkipped> skipped;            // unknown component keywords, reported
  std::map<std::string, int> Counts() const;  // type -> number
  double PipeLengthMm() const;                // sum of |P2 - P1| over PIPE
};

// Reads a PCF (any line ending, ISO-8859-1 or ASCII; fields separated by whitespace).
// Coordinates and bores are converted to mm (UNITS-CO-ORDS / UNITS-BORE MM or INCH).
// Throws InputError naming the file and line for a malformed line (e.g. an END-POINT without
// four numbers) or unknown units.
PcfFile ReadPcf(const std::filesystem::path& file);

struct DesignCloudOptions {
  double spacing_mm = 10.;  // between samples along and around each surface

  void Check() const;  // throws OptionError naming the field
};

struct DesignCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<int> component;                       // index into PcfFile::components per point
  std::map<std::string, int> sampled, not_sampled;  // type -> components
};

// Points on each component's surface: pipes as circles along P1 -> P2 (radius bore / 2),
// elbows/bends as a torus segment from the centre (tangent-intersection) point, the spine
// interpolated by quaternion slerp, reducers as cones, flanges as a short cylinder of 1.6x
// the pipe radius with its two annular faces, tees as a run plus a branch (the run taken as
// the two of the three points collinear through the centre, whatever their labels), valves as
// two flanges and a reducer pair. Supports and other known components are not sampled.
DesignCloud SampleDesign(const PcfFile& pcf, const DesignCloudOptions& options = {});

// Nominal cylinder design (the CFST specimen): diameter D, height H along +Y from the origin.
DesignCloud SampleCylinder(double diameter_mm, double height_mm,
                           const DesignCloudOptions& options = {});

}  // namespace tubescope
