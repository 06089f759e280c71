// Stagger correction (paper 002 eq. 11-13): when a pair moves on the floor after calibration,
// its cloud is offset from the other pair's. Horizontal slices through the upper,
// little-deformed part of the specimen are fitted with circles; pair A's and pair B's points
// of a slice share one circle once B is moved by P_M = (px, 0, pz) (R_M = I). All slices are
// fitted together (Ceres, robust loss), giving P_M.
#pragma once

#include <Eigen/Core>

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/util/options.h"

namespace tubescope {

// Where a fit starts when it is known to be near (a calibration draw moves the frame's points
// a little): the shift and oval term in the horizontal basis (HorizontalBasisOf) and the inlier
// limit of the fit it comes from. With one, the fit is a single solve from it with that limit
// instead of the rounds from the arcs' centres.
struct StaggerStart {
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  Eigen::Vector2d oval = Eigen::Vector2d::Zero();
  double limit_mm = 1e30;
};

struct StaggerOptions {
  double from_height_mm = 300.;  // slices between these heights above the base
  double to_height_mm = 650.;
  // Slices evenly spaced between the heights; with 44 slabs of 8 mm (8.1 mm apart) they tile
  // the band, every point of it used (the defaults: docs/decisions.md, "Stagger").
  int slices = 44;
  double thickness_mm = 8.;  // slab thickness of a slice
  double huber_mm = 0.5;     // the fit's Huber loss scale (mm)
  // Only the part of each pair's arc that faces the pair is used: points more than this
  // angle from the arc's middle (seen from the slice centre) are left out. 180 = whole arc.
  double max_arc_angle_deg = 180.;
  int min_points_per_pair = 100;  // a slice needs this many points from each pair (DIC: ~130)
  // Each pair's points of a slice are thinned evenly to at most this many for the fit.
  int max_points_per_pair = 1000;
  // Each slice's section is a circle plus a cos/sin 2t term (ovalization of the loaded tube);
  // false = plain circles (paper 002).
  bool ovalization = true;
  bool covariance = true;  // also the shift's covariance (off for the sigma's draws)
  // The covariance's clusters: each pair's arcs of this many neighbouring slices together (the
  // slices tile the band, so neighbours' residuals are correlated; stagger_correction.cc).
  int covariance_cluster_slices = 4;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("from_height_mm", s.from_height_mm);
    v("to_height_mm", s.to_height_mm);
    v("slices", s.slices);
    v("thickness_mm", s.thickness_mm);
    v("huber_mm", s.huber_mm);
    v("max_arc_angle_deg", s.max_arc_angle_deg);
    v("min_points_per_pair", s.min_points_per_pair);
    v("max_points_per_pair", s.max_points_per_pair);
    v("ovalization", s.ovalization);
    v("covariance", s.covariance);
    v("covariance_cluster_slices", s.covariance_cluster_slices);
  }
  void Check() const;
};

struct StaggerResult {
  bool ok = false;
  std::string message;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();  // P_M, world; add to pair B's points
  int slices_used = 0;
  double rms_mm = 0.;         // RMS (mm) of the section residuals of the points in the last fit
  double huber_cost_mm = 0.;  // sqrt(2 cost / residuals) of the robust (Huber) last fit
  // The covariance (mm^2) of the shift's horizontal components (world x and z made
  // perpendicular to up) from the last fit, each pair's arc of a slice taken as an
  // independent cluster of correlated residuals (stagger_correction.cc); zero where it could
  // not be computed.
  Eigen::Matrix2d fit_covariance = Eigen::Matrix2d::Zero();
  StaggerStart solution;  // the last fit's shift, oval term and inlier limit (a draw's start)
};

// How a pair's shift is estimated: the slice fit below, or the PointNet++ network
// (learned_stagger.h).
enum class StaggerMethod { kGeometric, kLearned };
constexpr std::array<NamedValue<StaggerMethod>, 2> Names(StaggerMethod) {
  return {{{StaggerMethod::kGeometric, "geometric"}, {StaggerMethod::kLearned, "learned"}}};
}

// One method's estimate of a pair's shift (world), with the time it took.
struct StaggerEstimate {
  std::string pair;
  StaggerMethod method = StaggerMethod::kGeometric;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  double seconds = 0.;
};

// The horizontal plane's basis the stagger estimates use: world x made perpendicular to `up`
// (unit), and ez = ex x up.
struct HorizontalBasis {
  Eigen::Vector3d ex, ez;
};
HorizontalBasis HorizontalBasisOf(const Eigen::Vector3d& up);

// Each point's sigma (mm, one per point of its pair) as a fit weight: residuals scaled by
// median sigma / sigma (so the Huber threshold stays in mm of a typical point). Both empty, or
// either not one per point of its pair: unweighted.
struct StaggerSigmas {
  std::span<const float> a, b;
};

// `up` is the specimen's up direction (unit), `base` a point on the base plane; the
// horizontal plane is spanned by world x and z made perpendicular to `up`. `sigmas`: weighted
// least squares. `start`: a single solve from it (StaggerStart). !ok with the reason when no
// slice has enough points of both pairs or the solve fails.
StaggerResult EstimateStagger(const std::vector<Eigen::Vector3f>& pair_a,
                              const std::vector<Eigen::Vector3f>& pair_b,
                              const Eigen::Vector3d& base, const Eigen::Vector3d& up,
                              const StaggerOptions& options = {}, const StaggerSigmas& sigmas = {},
                              const std::optional<StaggerStart>& start = std::nullopt);

}  // namespace tubescope
