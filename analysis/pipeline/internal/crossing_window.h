// The height field's estimate at a mesh crossing of the laser line (side +1: +X, -1: -X, in
// the section's frame: Y the height, X the laser axis): the points in its window (`half_h` mm
// in height, `half_arc` mm along the surface) and its model, a plane in (arc, height) or, where
// the smoothing keeps the height's curvature, a quadratic in height. Where the window holds too
// few points to pin the model (the mesh interpolated the crossing across a gap), the window is
// widened along the arc, and the model's value at the crossing is extrapolated from the wider
// window: its variance grows with the distance of the points from the crossing and with the
// shape's departure from the model over the wider window.
#pragma once

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace tubescope::internal {

struct WindowShape {
  double half_h = 0., half_arc = 0., radius = 0.;
  bool quadratic = false;
  int Terms() const { return quadratic ? 4 : 3; }
  // The fewest points a window needs to pin its model: three per term.
  std::size_t MinPoints() const { return static_cast<std::size_t>(3 * Terms()); }
};

// The window's point count, the variance of their radii about the model, the variance of the
// model's value at the crossing per unit point variance (1/n for a mean; 0: not estimated), the
// fraction of its points from each pair, and how far it was widened along the arc (1: not).
struct Window {
  std::size_t n = 0;
  double scatter_variance = 0.;
  double factor = 0.;
  std::map<std::string, double> fraction;
  double widened = 1.;
  std::size_t own_points = 0;  // the points in the unwidened window
};

bool InCrossingWindow(const Eigen::Vector3f& q, double h, int side, const WindowShape& s);

// The crossing's window at height `h`, widened ×2, ×4, ×8 along the arc while it has fewer than
// shape.MinPoints() points. `pair_of[i]` names the pair point i came from.
Window CrossingWindow(const std::vector<Eigen::Vector3f>& pts,
                      const std::vector<const std::string*>& pair_of, double h, int side,
                      const WindowShape& shape);

// A one-line flag for a mesh width whose crossings' windows were too sparse (widened, or not
// estimated at all), naming the side, the points and the window; empty when both are sound.
std::string CrossingFlag(const Window& plus_x, const Window& minus_x, const WindowShape& shape);

}  // namespace tubescope::internal
