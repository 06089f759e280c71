// One camera's material points through a test: a grid of subset centres over the specimen's
// region of the reference image, tracked into each later image against the reference (no drift),
// each point seeded by its last good warp; where that start does not converge, started again
// where its followed neighbours' motion puts it, and searched for where that fails too.
// A point lost in a frame (occluded, painted over) has no position there, never a guessed one,
// and is looked for again in the next frame from its last good warp.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <memory>
#include <vector>

#include "analysis/tracking/subset_tracker.h"

namespace tubescope {

// Subset centres every `step` px where the whole subset (radius r) lies inside `mask` (CV_8U,
// non-zero inside), row by row.
std::vector<cv::Point> GridInMask(const cv::Mat& mask, int step, int r);

struct CameraTrackFrame {
  int frame = 0;
  std::vector<TrackedPoint> points;  // one per grid point, in the grid's order
  int tracked = 0, lost = 0;
  double median_zncc = 0.;  // over the tracked points
  // The cost: IC-GN iterations over every attempt, the points started from their neighbours'
  // motion and the points searched for.
  long long iterations = 0;
  int from_neighbours = 0, searched = 0;
};

// Where each material point lies in the image its subset is taken from (the chain of
// references): the frame of that image, per point its place there (px; NaN where the point was
// dropped, being lost when the reference moved) and that place's standard deviation carried
// from the earlier links (px; zero at the first reference).
struct TrackChain {
  int reference_frame = 0;
  std::vector<Eigen::Vector2d> anchors;
  std::vector<Eigen::Vector2d> sigma_px;
};

class CameraTracks {
 public:
  // `search_px`: how far from its last good place a point is searched for (px).
  CameraTracks(const cv::Mat& reference, std::vector<cv::Point> centres,
               const TrackOptions& options = {}, int search_px = 20, int reference_frame = 0);
  // Points at sub-pixel places of the reference image: each subset is centred on the nearest
  // pixel and the point's position follows the subset's affine warp from there.
  CameraTracks(const cv::Mat& reference, const std::vector<Eigen::Vector2d>& anchors,
               const TrackOptions& options = {}, int search_px = 20, int reference_frame = 0);
  const ReferenceSubsets& reference() const { return *reference_; }
  // The points in `image` (frame number `frame`), in parallel; deterministic. Each point's
  // sigma includes the carried sigma of its chain.
  CameraTrackFrame Next(int frame, const cv::Mat& image);
  // Point i's position (raw px of the frame) under `warp`, a warp of its subset.
  Eigen::Vector2d Position(std::size_t i, const SubsetWarp& warp) const;
  // Moves the reference to the last frame given to Next() (`image`, frame `frame`): the points
  // it followed are taken from there with the sigma they had, the others are dropped; the next
  // frame starts from zero motion.
  void Rebase(const cv::Mat& image, int frame);
  const TrackChain& chain() const { return chain_; }
  // Restores a chain (its reference frame's `image`), e.g. when resuming; throws Error when the
  // count differs.
  void SetChain(const cv::Mat& image, TrackChain chain);
  // Each point's start for the next frame (its last good warp) and whether (and how well) the
  // last frame followed it: saved with a frame's results and restored, a resumed run continues
  // exactly where the previous one stopped.
  const std::vector<SubsetWarp>& seeds() const { return last_good_; }
  void set_seeds(std::vector<SubsetWarp> seeds);  // throws Error when the count differs
  const std::vector<Eigen::Vector2d>& last_sigma_px() const { return last_sigma_; }  // NaN: lost
  void set_last_sigma_px(std::vector<Eigen::Vector2d> sigma);  // throws Error likewise
  // Where (px of a later image) the followed points' subsets can lie in the next frame: around
  // their seeds, as far as the search and the subsets reach (empty when none can be followed).
  cv::Rect Region() const;

 private:
  std::shared_ptr<const ReferenceSubsets> reference_;  // SubsetTracker keeps a reference to it
  TrackOptions options_;
  TrackChain chain_;
  std::vector<SubsetWarp> last_good_;
  std::vector<Eigen::Vector2d> last_sigma_;
  int search_px_;
};

}  // namespace tubescope
