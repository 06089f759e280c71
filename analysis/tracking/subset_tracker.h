// Following material points through a test in one camera's images: each point's subset of the
// reference image is matched in a later image by inverse-compositional Gauss-Newton (IC-GN) on
// the zero-normalized sum of squared differences, with a first-order (affine) shape function,
// both images lightly smoothed (TrackOptions::prefilter_sigma_px), the later one interpolated as
// a cubic B-spline. The reference subsets' intensities,
// gradients and Hessians are computed once (ReferenceSubsets) and serve every later image:
// always against the reference, so no error accumulates from frame to frame; each frame starts
// from a guess (typically the previous frame's solution). A point whose correlation fails is
// lost with the reason, never guessed.
#pragma once

#include <opencv2/core/mat.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "analysis/stereo/bspline_image.h"
#include "core/util/options.h"

namespace tubescope {

struct TrackOptions {
  int subset_radius = 12;  // subset (2r + 1)^2 pixels
  int max_iterations = 30;
  double tolerance = 1e-3;    // stop when the update moves the subset's corners less (px)
  double min_zncc = 0.9;      // below: lost (a changed surface, flaking paint, occlusion)
  double max_update_px = 3.;  // converged farther from the start than this: a jump, lost
  double min_contrast = 2.;   // a subset's grey-level RMS about its mean below: too flat
  // Both images smoothed by a Gaussian of this standard deviation (px) before matching: the
  // cubic spline's sub-pixel interpolation bias and the noise fall; 0: the raw images.
  double prefilter_sigma_px = 0.6;
  // A match whose residual (ZNSSD) exceeds this many times the one both images' noise
  // explains, in standard deviations, is lost: the pattern itself changed there (flaking
  // paint, a shadow), and its place would carry that change's texture as error. 0: no limit.
  // (A deformation the affine shape cannot follow raises the residual too: a lower limit loses
  // points at a bulge seen with few pixels; docs/tracking.md.)
  double max_residual_ratio = 2.5;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("subset_radius", s.subset_radius);
    v("max_iterations", s.max_iterations);
    v("tolerance", s.tolerance);
    v("min_zncc", s.min_zncc);
    v("max_update_px", s.max_update_px);
    v("min_contrast", s.min_contrast);
    v("prefilter_sigma_px", s.prefilter_sigma_px);
    v("max_residual_ratio", s.max_residual_ratio);
  }
  void Check() const;  // throws OptionError naming the field
};

// A subset's warp from the reference to a later image, on the offsets (dx, dy) from the
// reference centre (x, y): x' = x + u + (1 + ux) dx + uy dy, y' = y + v + vx dx + (1 + vy) dy.
struct SubsetWarp {
  double u = 0., v = 0., ux = 0., uy = 0., vx = 0., vy = 0.;
};

enum class TrackStatus {
  kOk,
  kOutside,         // the reference subset or the warped one leaves the image
  kFlat,            // the reference subset has too little contrast to be followed
  kNotConverged,    // no convergence in max_iterations, or an implausible (folded) shape
  kJump,            // converged beyond max_update_px from the start
  kLowCorrelation,  // ZNCC below min_zncc
  kDropped,         // lost when the reference moved to a later frame (CameraTracks::Rebase)
  kChanged,         // residual beyond TrackOptions::max_residual_ratio: the pattern changed
};
std::string ToString(TrackStatus s);

struct TrackedPoint {
  SubsetWarp warp;
  double zncc = 0.;
  int iterations = 0;     // IC-GN iterations over every attempt that led here (a cost)
  bool searched = false;  // started from the place the search found (Find)
  TrackStatus status = TrackStatus::kOutside;
  // The position's matching standard deviation (px) from the image noise and the subset's
  // gradients: sigma_u^2 = 2 sigma_n^2 (H^-1 J^T C J H^-1)_uu (C the prefiltered noise's
  // correlation), likewise v; inflated where the match's residual exceeds the noise's.
  double sigma_u_px = 0., sigma_v_px = 0.;
  bool ok() const { return status == TrackStatus::kOk; }
};

// The reference image's subsets around `centres` (pixel positions), ready for IC-GN: each one's
// zero-mean intensities, steepest-descent images and inverse Hessian. One channel, any depth.
class ReferenceSubsets {
 public:
  ReferenceSubsets(const cv::Mat& reference, std::vector<cv::Point> centres,
                   const TrackOptions& options = {});
  std::size_t size() const { return centres_.size(); }
  const cv::Point& centre(std::size_t i) const { return centres_[i]; }
  // kOk, or why the subset cannot be followed at all (kOutside, kFlat).
  TrackStatus usable(std::size_t i) const { return subsets_[i].status; }
  const TrackOptions& options() const { return options_; }
  double noise_sigma() const { return noise_; }

 private:
  friend class SubsetTracker;
  struct Subset {
    TrackStatus status = TrackStatus::kOutside;
    std::vector<double> f;  // intensities minus their mean, row by row
    // The steepest-descent images (u, ux, uy, v, vx, vy) one after the other: image j's pixel
    // k at [j * n + k].
    std::vector<double> sd;
    std::array<double, 6> sd_f{};    // sum over the pixels of sd f, per image
    std::array<double, 6> sd_sum{};  // sum of sd, per image
    std::array<double, 36> h_inv{};  // inverse Hessian, row-major
    double f_norm = 0.;              // sqrt(sum f^2)
    // The translation's variance per image noise variance (px^2 per grey level^2), the
    // prefilter's noise correlation included.
    double var_u = 0., var_v = 0.;
  };
  std::vector<cv::Point> centres_;
  std::vector<Subset> subsets_;
  TrackOptions options_;
  double noise_ = 0.;
  double kept_variance_ = 1.;  // the prefilter's share of white noise's variance per pixel
};

// A later image against the reference subsets. Track() is thread-safe.
class SubsetTracker {
 public:
  // `residual_limit` false: no match is lost by TrackOptions::max_residual_ratio (a match
  // across a stereo pair, whose residual holds the views' perspective difference). `region`
  // (px of `image`): where the subsets can lie in it; only that part is prepared, so a subset
  // leaving it is kOutside (empty: the whole image).
  SubsetTracker(const ReferenceSubsets& reference, const cv::Mat& image, bool residual_limit = true,
                const cv::Rect& region = {});
  // Subset i from `start` (e.g. its warp in the previous frame).
  TrackedPoint Track(std::size_t i, const SubsetWarp& start) const;
  // The same; where that start does not converge to a match, the subset is first searched for
  // (normalized cross-correlation of the reference subset as it is, whole pixels) within
  // `search_px` of it and tracked from the best place found: motions between frames larger
  // than IC-GN's reach (a few pixels) are found, and the jump check is relative to that place.
  TrackedPoint Track(std::size_t i, const SubsetWarp& start, int search_px) const;
  // The search alone: subset i searched for within `search_px` of `start` and tracked from the
  // best place found (the result from `start` as it is where the window leaves the image).
  TrackedPoint Find(std::size_t i, const SubsetWarp& start, int search_px) const;
  // The later image's cubic B-spline coefficients (CV_64F; its prepared part, from origin()).
  const cv::Mat& coefficients() const { return image_.coefficients(); }
  const cv::Point& origin() const { return origin_; }

 private:
  // The best whole-pixel place of subset i within `radius` of `start` (its translation
  // replaced), or nullopt where the window leaves the image.
  std::optional<SubsetWarp> Search(std::size_t i, const SubsetWarp& start, int radius) const;

  const ReferenceSubsets& reference_;
  cv::Point origin_;  // the prepared part's top left corner in the image
  cv::Mat image_f_;   // CV_32F (prefiltered), for the search
  BsplineImage image_;
  double noise_ = 0.;
  bool residual_limit_ = true;
};

}  // namespace tubescope
