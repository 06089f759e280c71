// One camera's material points through a test: a grid of subset centres over the specimen's
// region of the reference image, tracked into each later image against the reference (no drift),
// each point seeded by its last good warp and searched for where that start does not converge.
// A point lost in a frame (occluded, painted over) has no position there, never a guessed one,
// and is looked for again in the next frame from its last good warp.
#pragma once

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
};

class CameraTracks {
 public:
  // `search_px`: how far from its last good place a point is searched for (px).
  CameraTracks(const cv::Mat& reference, std::vector<cv::Point> centres,
               const TrackOptions& options = {}, int search_px = 20);
  // Subsets shared with another camera's tracks (e.g. a pair's left reference subsets followed
  // in the right camera's images), each point starting from `start` (one per subset).
  CameraTracks(std::shared_ptr<const ReferenceSubsets> reference, std::vector<SubsetWarp> start,
               int search_px = 20);
  const ReferenceSubsets& reference() const { return *reference_; }
  std::shared_ptr<const ReferenceSubsets> shared_reference() const { return reference_; }
  // The points in `image` (frame number `frame`), in parallel; deterministic.
  CameraTrackFrame Next(int frame, const cv::Mat& image);
  // Each point's start for the next frame (its last good warp): saved with a frame's results
  // and restored, a resumed run continues exactly where the previous one stopped.
  const std::vector<SubsetWarp>& seeds() const { return last_good_; }
  void set_seeds(std::vector<SubsetWarp> seeds);  // throws Error when the count differs

 private:
  std::shared_ptr<const ReferenceSubsets> reference_;  // SubsetTracker keeps a reference to it
  std::vector<SubsetWarp> last_good_;
  int search_px_;
};

}  // namespace tubescope
