#include "analysis/tracking/camera_tracks.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>

#include <fmt/core.h>

#include "core/util/error.h"

namespace tubescope {

std::vector<cv::Point> GridInMask(const cv::Mat& mask, int step, int r) {
  cv::Mat inside;
  // Erode by the subset: a centre is kept where its whole square lies in the mask.
  cv::erode(mask != 0, inside, cv::getStructuringElement(cv::MORPH_RECT, {2 * r + 1, 2 * r + 1}),
            {-1, -1}, 1, cv::BORDER_CONSTANT, 0);
  std::vector<cv::Point> out;
  for (int y = r; y < mask.rows - r; y += step) {
    for (int x = r; x < mask.cols - r; x += step) {
      if (inside.at<std::uint8_t>(y, x)) out.emplace_back(x, y);
    }
  }
  return out;
}

CameraTracks::CameraTracks(const cv::Mat& reference, std::vector<cv::Point> centres,
                           const TrackOptions& options, int search_px)
    : reference_(std::make_shared<const ReferenceSubsets>(reference, std::move(centres), options)),
      last_good_(reference_->size()),
      search_px_(search_px) {}

CameraTracks::CameraTracks(std::shared_ptr<const ReferenceSubsets> reference,
                           std::vector<SubsetWarp> start, int search_px)
    : reference_(std::move(reference)), last_good_(std::move(start)), search_px_(search_px) {
  last_good_.resize(reference_->size());
}

void CameraTracks::set_seeds(std::vector<SubsetWarp> seeds) {
  if (seeds.size() != last_good_.size()) {
    throw Error(fmt::format("tracking seeds: {} points given, {} expected", seeds.size(),
                            last_good_.size()));
  }
  last_good_ = std::move(seeds);
}

CameraTrackFrame CameraTracks::Next(int frame, const cv::Mat& image) {
  const SubsetTracker tracker(*reference_, image);
  CameraTrackFrame out;
  out.frame = frame;
  out.points.resize(reference_->size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(reference_->size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      const auto k = static_cast<std::size_t>(i);
      out.points[k] = tracker.Track(k, last_good_[k], search_px_);
    }
  });
  std::vector<double> zncc;
  for (std::size_t k = 0; k < out.points.size(); ++k) {
    if (!out.points[k].ok()) {
      ++out.lost;
      continue;
    }
    last_good_[k] = out.points[k].warp;
    zncc.push_back(out.points[k].zncc);
    ++out.tracked;
  }
  if (!zncc.empty()) {
    const auto mid = zncc.begin() + static_cast<std::ptrdiff_t>(zncc.size() / 2);
    std::nth_element(zncc.begin(), mid, zncc.end());
    out.median_zncc = *mid;
  }
  return out;
}

}  // namespace tubescope
