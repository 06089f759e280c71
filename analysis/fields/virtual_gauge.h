// Virtual strain gauges on the tracked surface (docs/tracking.md): a gauge is the material line
// of its length centred at a height and an angle of the specimen frame at the reference frame,
// along the hoop or the axis; its reading is that line's engineering strain (delta L / L, what
// a foil gauge reads) from the displacements of the followed points along it, with its
// standard deviation. A gauge whose line has too few followed points has no value and says
// why, never a stale number.
#pragma once

#include <optional>
#include <string>

#include "analysis/fields/frame_field.h"

namespace tubescope {

enum class GaugeDirection { kHoop, kAxial };

struct GaugeSpec {
  std::string name;
  double height_mm = 0.;  // specimen frame of the reference frame
  double angle_deg = 0.;  // from X towards Z, as the strain export's angle_deg
  GaugeDirection direction = GaugeDirection::kHoop;
  double length_mm = 20.;
};

// "NAME:HEIGHT_MM:ANGLE_DEG:hoop|axial:LENGTH_MM"; throws Error naming the text and the part
// that is wrong.
GaugeSpec ParseGauge(const std::string& text);

struct GaugeReading {
  std::optional<double> strain;  // engineering, mm/mm
  double sigma = 0.;             // its standard deviation (matching part), mm/mm
  int points = 0;                // followed points the reading is fitted to
  std::string reason;            // why there is no value (empty when there is one)
};

// Points within this distance across the line (mm on the reference surface) are fitted: one
// and a half grid spacings (8.5 mm), so that a line has two rows of points beside it.
constexpr double kGaugeBandMm = 12.;

// A reading from the points' own strains is kept only within this many of the line fit's sigmas
// of that fit (as the strain window's growth, StrainOptions::grow_consistency).
constexpr double kGaugeConsistency = 2.;

// The gauge's reading in `field`: each displacement component fitted (weighted by its sigma)
// over the followed points within the line's length and kGaugeBandMm across it, as a function
// of the distance along the line and across it (second order from 10 points; second order across
// only where they lie in three rows beside the line; else linear); the line's stretch from the
// mean slopes along it (and, along the hoop, the mean radial displacement over the radius).
// Where those points' own engineering strains (at least 2), fitted the same way and taken along
// the line (their mean where they are not in three rows), lie within kGaugeConsistency of the
// fit's sigmas of it, they are the reading instead, with the mean of their sigmas. No value with
// fewer than 6 points or where either half of the line has fewer than 2.
GaugeReading ReadGauge(const GaugeSpec& gauge, const FrameField& field);

}  // namespace tubescope
