// Unwrapped radial map of a frame: the mesh's radial deviation from the fitted
// cylinder, binned by angle around the axis (0-360°, from the specimen X axis towards Z) and
// height, the bulge's peak located on it, and a PNG rendering with a diverging colour map.
#pragma once

#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "analysis/surface/radial_map.h"
#include "analysis/surface/specimen_frame.h"
#include "analysis/surface/surface_mesh.h"

namespace tubescope {

struct BulgePeak {
  bool ok = false;           // a window with enough data exists
  bool significant = false;  // amplitude >= the threshold given to FindBulgePeak
  double amplitude_mm = 0.;  // 5x5-bin mean deviation at the peak
  double height_mm = 0.;
  double angle_deg = 0.;
};

// A frame's mesh (in its own specimen frame `current`) re-expressed in a reference frame
// (e.g. the first frame's: `reference`, cylinder radius `reference_radius_mm`), with the
// deviation recomputed from the reference cylinder. The frame's own fit follows the sway of
// the loaded column (its straight axis tilts with the top), which shows as a cos θ term in
// its deviations; against the first frame's cylinder the bulge is where it really is.
TriangleMesh InReferenceFrame(const TriangleMesh& mesh, const SpecimenFrame& current,
                              const SpecimenFrame& reference, double reference_radius_mm);

// Largest outward deviation averaged over 5x5 bins (20° x 25 mm by default); windows with
// fewer than 20 of 25 bins filled are skipped, so the narrow streaks stereo leaves at the
// silhouettes do not count. The angle is the direction of the first harmonic fitted to the
// peak's rows (with a second harmonic for ovalization), not the arg-max of a flat top.
// `significant_mm`: below it the largest window is reported but not called a bulge (an
// undeformed frame's stereo noise, sway and border effects stay under 1 mm on our rigs).
BulgePeak FindBulgePeak(const RadialMap& map, double significant_mm = 1.0);

// Colour image (BGR): angle left to right, height bottom to top, blue (inward) - white -
// red (outward) over ±range_mm, grey where empty, the peak circled, axes and a colour bar
// labelled in mm; a significant peak is circled, otherwise the caption says there is none.
cv::Mat RenderRadialMap(const RadialMap& map, double range_mm, const BulgePeak& peak);
// The same map of another quantity (e.g. a strain in microstrain): the colour bar over ±range
// labelled in `unit`, `caption` above the map, no peak.
cv::Mat RenderAngleHeightMap(const RadialMap& map, double range, const std::string& unit,
                             const std::string& caption);
void WritePng(const std::filesystem::path& file, const cv::Mat& image);

}  // namespace tubescope
