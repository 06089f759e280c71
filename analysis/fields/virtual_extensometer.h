// Virtual extensometers on the tracked surface (docs/tracking.md): two material points, each at a
// height and an angle of the specimen frame at the reference frame (two heights at one angle: a
// generator's extensometer); the reading is the change of their straight distance since the
// reference (mm) and that change over the distance (engineering strain), with its standard
// deviation. An end without enough followed points around it gives no value and says why.
#pragma once

#include <optional>
#include <string>

#include "analysis/fields/frame_field.h"

namespace tubescope {

struct ExtensometerSpec {
  std::string name;
  double height1_mm = 0., angle1_deg = 0.;  // the first end (specimen frame of the reference)
  double height2_mm = 0., angle2_deg = 0.;  // the second end
};

// "NAME:HEIGHT1_MM:ANGLE1_DEG:HEIGHT2_MM:ANGLE2_DEG"; throws Error naming the text and the part
// that is wrong (two ends less than 1 mm apart included).
ExtensometerSpec ParseExtensometer(const std::string& text);

struct ExtensometerReading {
  double length_mm = 0.;            // the ends' distance at the reference (mm)
  std::optional<double> change_mm;  // its change since the reference (mm)
  double sigma_mm = 0.;             // the change's standard deviation (matching part, mm)
  int points = 0;                   // followed points at the emptier end
  std::string reason;               // why there is no value (empty when there is one)
};

// Each end's displacement is fitted over the followed points within this distance of it (mm on
// the reference surface): two grid spacings.
constexpr double kExtensometerEndMm = 12.;

// The reading in `field`: each end's displacement from a weighted fit of each component over the
// followed points within kExtensometerEndMm (second order from 10 points, else first), taken at
// the end; the ends placed on the reference cylinder of the points' median radius. No value when
// an end has fewer than 4 points.
ExtensometerReading ReadExtensometer(const ExtensometerSpec& e, const FrameField& field);

}  // namespace tubescope
