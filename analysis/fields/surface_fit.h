// Local fits of the tracked displacement over the reference surface, shared by the virtual
// gauges and extensometers (docs/tracking.md): points placed by their distance along and across a
// direction on the unrolled reference cylinder (mm), each with its radial / tangential / axial
// displacement and their standard deviations.
#pragma once

#include <array>
#include <vector>

#include "analysis/fields/frame_field.h"

namespace tubescope {

// The tube's radius at the reference: the median distance of the points from the axis (mm; 0
// without points).
double MedianRadius(const FrameField& field);

struct SurfaceSample {
  double along = 0., across = 0.;      // mm on the unrolled reference surface
  std::array<double, 3> u{}, sigma{};  // radial, tangential, axial (mm)
};

// A followed point's sample about (height_mm, angle_deg) of the reference surface of radius R:
// along the hoop (`hoop`) or the axis; none for a point without a displacement.
bool SampleAbout(const FieldPoint& p, double height_mm, double angle_deg, double R, bool hoop,
                 SurfaceSample& out);

// Which terms a fit has beyond u = a + b along + c across: none, e across^2 (a quantity that
// varies across the line, a bulge's flank, without its curvature biasing the line's value), or
// the full second order d along^2 + e across^2 + f along across.
enum class FitTerms { kLinear, kAcrossQuadratic, kQuadratic };

// One displacement component fitted over the samples with those terms, weighted by 1 / sigma^2:
// its mean over a line of length L along (a + d L^2 / 12; L = 0: the value at the centre), its
// mean slope along (b), and their variances.
struct LineFit {
  double mean = 0., slope = 0., var_mean = 0., var_slope = 0.;
};
LineFit FitComponent(const std::vector<SurfaceSample>& s, int component, FitTerms terms, double L);

// From this many points on the displacement is fitted to second order (a bulge's curvature
// stays out of the mean and the slope).
constexpr std::size_t kQuadraticPoints = 10;

}  // namespace tubescope
