// The learned stagger correction (seed 002's second method): a PointNet++ network
// (analysis/stagger/stagger_net.cc, libtorch) regresses the shift P_M = (px, pz) that moves pair
// B's cloud onto pair A's from the two pairs' points of the upper, little-deformed part of the
// specimen. This header holds what needs no torch: the network's input (its normalization,
// documented in docs/stagger-learned.md), the training samples and their augmentation.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "analysis/stagger/stagger_correction.h"

namespace tubescope {

class StaggerNet;

// Both pairs' points of the stagger band in the horizontal frame: (x, h, z) with x and z along
// world x and z made perpendicular to `up` (as the geometric fit's), h the height above the
// base; points outside [from_height_mm, to_height_mm] are left out.
struct StaggerCloud {
  std::vector<Eigen::Vector3f> reference, moved;  // pair A (stays), pair B (to be shifted)
};
StaggerCloud ToStaggerFrame(const std::vector<Eigen::Vector3f>& pair_a,
                            const std::vector<Eigen::Vector3f>& pair_b, const Eigen::Vector3d& base,
                            const Eigen::Vector3d& up, const StaggerOptions& band);

// The horizontal shift (x, z of the stagger frame) as a world vector, and back.
Eigen::Vector3d StaggerFrameToWorld(const Eigen::Vector2d& shift, const Eigen::Vector3d& up);
Eigen::Vector2d WorldToStaggerFrame(const Eigen::Vector3d& shift, const Eigen::Vector3d& up);

// The network's input: `points_per_pair` points of each pair drawn with `rng` (all of them,
// repeated, where a pair has fewer), normalized by the algebraic circle through both pairs'
// points as they are (uncorrected): position ((x - cx) / R, (h - h_mid) / R, (z - cz) / R), and
// six features: +1 reference / -1 moved pair, the radial residual e = (r - R) /
// kResidualScaleMm, e times the radial direction's x and z, and that direction (x, z).
constexpr int kStaggerFeatures = 6;
struct StaggerNetInput {
  std::vector<float> xyz;       // n x 3, row-major
  std::vector<float> features;  // n x kStaggerFeatures
  int points = 0;
};
constexpr double kResidualScaleMm = 0.5;
constexpr double kShiftScaleMm = 4.;  // the network's outputs times this are millimetres
StaggerNetInput MakeNetInput(const StaggerCloud& cloud, int points_per_pair, std::mt19937& rng);

// One training example: a processed frame's clouds and the true P_M of its moved pair.
struct StaggerSample {
  StaggerCloud cloud;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();  // stagger frame, mm
  std::string source;                               // "record frame N"
};

struct AugmentOptions {
  double max_shift_mm = 10.;  // new shifts: direction uniform, length uniform in [0, this]
  double min_scale = 0.6;     // diameter scale range
  double max_scale = 1.6;
  double bulge_probability = 0.3;
  double max_bulge_mm = 3.;
  double max_noise_mm = 0.08;  // extra Gaussian noise per point, sigma drawn in [0, this]
  double min_keep = 0.5;       // point density: this fraction of the points kept at least
};

// The sample with its moved pair put back by its true shift, then rotated about the axis by a
// random angle, scaled radially, given a bulge (sometimes), noise and fewer points, and moved
// by a new random shift (returned in `shift`): beyond max_shift_mm the network has not been
// trained (a 7.5 mm shift with a 6 mm model was underestimated by ~1 mm).
StaggerCloud Augment(const StaggerSample& sample, const AugmentOptions& options, std::mt19937& rng,
                     Eigen::Vector2d& shift);

// How the network is applied to one frame. Each pass runs the network on `draws` inputs (the
// clouds rotated about the vertical by k * 360 deg / draws, fresh points drawn; each
// prediction rotated back) and averages them; each further pass first moves pair B by the
// shift found so far and adds what the network still sees (iterative refinement: the
// network's error grows with the shift it is shown).
struct LearnedStaggerOptions {
  int iterations = 2;
  int draws = 8;
  // A known start (stagger frame, mm): the passes refine it instead of starting at zero (the
  // uncertainty's calibration draws start at the frame's own estimate, with one pass).
  std::optional<Eigen::Vector2d> start;
};

// The learned estimate of P_M (world) for pair B onto pair A: the band's heights and
// min_points_per_pair from `band`; the input's points drawn with a fixed seed, so the same
// clouds give the same shift. Not ok (with the reason) when a pair has too few band points.
StaggerResult EstimateStaggerLearned(const std::vector<Eigen::Vector3f>& pair_a,
                                     const std::vector<Eigen::Vector3f>& pair_b,
                                     const Eigen::Vector3d& base, const Eigen::Vector3d& up,
                                     const StaggerOptions& band, const StaggerNet& net,
                                     const LearnedStaggerOptions& how = {});
// The same on clouds already in the stagger frame: the shift in that frame (mm).
Eigen::Vector2d PredictStaggerShift(const StaggerCloud& cloud, const StaggerNet& net,
                                    const LearnedStaggerOptions& how);

// The model shipped with TubeScope (models/stagger-pointnet2.pt in the source tree), and the
// model an option names (empty: the shipped one).
std::filesystem::path DefaultStaggerModel();
std::filesystem::path StaggerModelPath(const std::string& option);

}  // namespace tubescope
