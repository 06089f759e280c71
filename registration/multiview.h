// Global multi-view refinement (seed 001, "loop closure"): views of one object, each a cloud in
// its own frame with an estimated pose (view -> global, e.g. from the board pose or pairwise
// ICP), and point correspondences between pairs of views (feature matches). PCL's LUM
// (Lu-Milios as extended to 6 DoF by Borrmann et al.) moves every view but the first so that
// corresponding points meet; ELCH (explicit loop closing) spreads the loop-closing error of the
// pair (last -> first) along the chain of views, for comparison.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <utility>
#include <vector>

#include "core/util/options.h"
#include "registration/icp.h"

namespace tubescope {

struct ViewLink {
  int from = 0, to = 0;
  std::vector<std::pair<int, int>> matches;  // (index in view `from`, index in view `to`)
};

struct MultiView {
  std::vector<Cloud> views;                      // points in each view's own frame
  std::vector<Eigen::Isometry3d> T_global_view;  // estimated pose of each view
  std::vector<ViewLink> links;                   // the graph's edges
};

enum class LoopMethod { kLum, kElch };
std::string ToString(LoopMethod m);  // "lum", "elch"
LoopMethod ParseLoopMethod(const std::string& s);

struct LoopOptions {
  LoopMethod method = LoopMethod::kLum;
  int max_iterations = 20;    // LUM's linearize-and-solve rounds
  double convergence = 1e-6;  // LUM stops when the mean pose update is below this

  void Check() const;  // throws OptionError naming the field
};

struct LoopResult {
  std::vector<Eigen::Isometry3d> T_global_view;  // refined; view 0 is kept as given
  double rms_before_mm = 0., rms_after_mm = 0.;  // of the matched points' distances (global)
  bool diverged = false;  // the refinement made the matches worse: the input poses are kept
  double seconds = 0.;
};

// Throws Error for a link naming a view that does not exist or a match index out of range,
// and (ELCH) when there is no link closing the loop between the last view and the first.
LoopResult RefineViews(const MultiView& input, const LoopOptions& options = {});

// RMS distance (mm) between matched points with the given poses.
double MatchRms(const MultiView& input, const std::vector<Eigen::Isometry3d>& T_global_view);

}  // namespace tubescope
