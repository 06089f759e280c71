// The uncertainty of a frame's measurements (docs/uncertainty.md).
//  * calibration: Monte Carlo. Each pair's calibration is drawn from its covariance
//    (calibration.yaml `covariance`), every point is moved to where the drawn calibration
//    would triangulate the same two image points, in the world frame the drawn calibration
//    would have found from the world-board image (the gauge is the board: with the
//    calibration's `world_covariance`, the board view's pose is drawn jointly with the cameras,
//    the world board's corner noise moving both; older calibrations: its corners, with their
//    detection noise drawn independently, triangulated and fitted to the board as `calibrate`
//    does), and the corrected chain
//    (stagger, cylinder, mesh, sections) is measured again; the RMS of the draws' change is
//    the sigma.
//  * matching: each DIC point's disparity sigma through the triangulation (the point moves
//    along (P - C) / d, C the left camera centre), its radial part averaged as the estimator
//    averages the points.
//  * fit: the points' own scatter about the estimate beyond what matching explains.
//  * stagger: the stagger fit's covariance (StaggerResult::covariance) on the diameter
//    (at most one to one: the moved pair's half of a section moves with it).
// The parts are taken as independent: sigma^2 = their sum.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "calibration/calibration.h"
#include "calibration/calibration_covariance.h"
#include "core/record/measurement.h"
#include "core/record/rig.h"
#include "core/util/options.h"

namespace tubescope {

struct UncertaintyOptions {
  // Calibrations drawn per frame (0: no calibration part, and no sigma is stored); 12 leave
  // the sigma a relative error of ~20 % (docs/decisions.md, "Uncertainty").
  int samples = 12;
  std::uint64_t seed = 19;  // the draws of frame f use seed + f: a rerun gives the same digits
  // Every draw_stride-th point of each pair's cloud is moved by the draws (1: every point);
  // with fewer points the draws' changes are taken from those points measured with the nominal
  // calibration (docs/uncertainty.md, "Cost").
  int draw_stride = 3;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("samples", s.samples);
    v("seed", s.seed);
    v("draw_stride", s.draw_stride);
  }
  void Check() const;
};

using PairClouds = std::map<std::string, std::vector<Eigen::Vector3f>>;

// Each pair's points as a calibration drawn from the pairs' covariances would have
// triangulated them. Pairs whose calibration has no covariance stay put.
class CalibrationSampler {
 public:
  CalibrationSampler(const Calibration& calibration, const Rig& rig);
  // Pairs with a covariance (none: sampling is pointless).
  const std::vector<std::string>& pairs() const { return sampled_; }

  // The points' image coordinates in both cameras of their pair (nominal calibration), kept
  // for the draws that follow.
  void SetClouds(const PairClouds& clouds);
  PairClouds Draw(std::mt19937_64& rng) const { return Apply(DrawCalibration(rng)); }
  // The same in two steps: the draw (sequential: the generator's order fixes the digits) and
  // the clouds it gives (thread-safe).
  struct DrawnPair {
    Eigen::VectorXd parameters;      // calibration_covariance.h's 24
    Eigen::VectorXd board_noise_px;  // the world board's corners' noise (no world_covariance)
    // The world board view's pose change (angle-axis rad, mm; with a world_covariance).
    Eigen::Matrix<double, 6, 1> gauge = Eigen::Matrix<double, 6, 1>::Zero();
  };
  struct Drawn {
    std::map<std::string, DrawnPair> pairs;
  };
  Drawn DrawCalibration(std::mt19937_64& rng) const;
  PairClouds Apply(const Drawn& drawn) const;
  // The pair's left camera pose in the world as the drawn calibration would have found it
  // from the world board (with Drawn{}: as the nominal one did), for diagnostics.
  Eigen::Isometry3d WorldFromLeft(const std::string& pair, const Drawn& drawn) const;
  // One pair's cloud as a drawn calibration would have measured it; the nominal one
  // (parameters Nominal(pair), no noise, no gauge change) gives the cloud back.
  std::vector<Eigen::Vector3f> Moved(const std::string& pair, const DrawnPair& drawn) const;
  // How far (world mm) each of the pair's points moves under `drawn` (Moved less the cloud).
  std::vector<Eigen::Vector3d> Shifts(const std::string& pair, const DrawnPair& drawn) const;
  // The same with `parameters` and the world board's corners found `board_noise_px` (left then
  // right camera's, 2 per corner; empty = none) off.
  std::vector<Eigen::Vector3f> Moved(const std::string& pair, const Eigen::VectorXd& parameters,
                                     const Eigen::VectorXd& board_noise_px = {}) const {
    return Moved(pair, DrawnPair{parameters, board_noise_px});
  }
  const Eigen::VectorXd& Nominal(const std::string& pair) const { return models_.at(pair).nominal; }

 private:
  struct PairModel {
    std::string left, right;
    Eigen::VectorXd nominal;  // calibration_covariance.h's 24 parameters
    // covariance = root root^T: 24 square, or 30 with the world board view's pose (joint).
    Eigen::MatrixXd root;
    bool joint() const { return root.rows() == kGaugeParameters; }
    Eigen::Isometry3d T_world_left;
    // The world board's corners both cameras see (world mm) and their pixels.
    std::vector<Eigen::Vector3d> board;
    std::vector<Eigen::Vector2d> board_left_px, board_right_px;
    Eigen::Isometry3d T_world_left_nominal;  // from the board with the nominal parameters
    std::vector<Eigen::Vector3f> points;     // the cloud set by SetClouds
    std::vector<Eigen::Vector2d> left_px, right_px;
    std::vector<Eigen::Vector3d> nominal_world;  // points re-triangulated nominally
    double corner_sigma_px = 0.;  // the calibration's corner noise (0: the board's not drawn)
  };
  // The left camera's world pose the drawn calibration would have found (as Moved).
  static Eigen::Isometry3d WorldFromBoard(const PairModel& m, const DrawnPair& drawn);
  std::map<std::string, PairModel> models_;
  std::vector<std::string> sampled_;
};

// Each point's reference and current world places (mm), as the nominal calibration
// triangulated them from its pixels in the reference frame and in a later one.
struct PlacePairs {
  std::vector<Eigen::Vector3d> reference, current;  // one per point
};

// Per pair of `places`, the covariance (world, mm^2) of each point's displacement (current less
// reference place) over `samples` calibrations drawn from the pairs' covariances (generator
// seeded `seed`): each draw moves both places to where it would have triangulated the same
// pixels, so what moves both alike (the world frame, a scale common to both) largely cancels.
// Zero for pairs without a covariance or with samples < 2. Replaces the sampler's clouds.
std::map<std::string, std::vector<Eigen::Matrix3d>> DisplacementCovariances(
    CalibrationSampler& sampler, const std::map<std::string, PlacePairs>& places, int samples,
    std::uint64_t seed);

// The two image points (raw pixels) triangulated with the pair's 24 parameters: the midpoint
// of the two rays, in the left camera's frame (mm). Exposed for tests.
std::vector<Eigen::Vector3d> TriangulateWithParameters(
    const Eigen::VectorXd& parameters, const std::vector<Eigen::Vector2d>& left_px,
    const std::vector<Eigen::Vector2d>& right_px);

// The RMS over the draws of (value in draw k - nominal value); nullopt values (an estimator
// that failed in a draw) are left out; nullopt when fewer than 2 draws gave a value.
std::optional<double> DrawRms(double nominal, const std::vector<std::optional<double>>& draws);

}  // namespace tubescope
