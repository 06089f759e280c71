#include "analysis/tracking/camera_tracks.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/core.h>

#include "analysis/tracking/internal/frame_starts.h"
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

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

cv::Point Nearest(const Eigen::Vector2d& p) {
  if (!p.allFinite()) return {0, 0};  // a dropped point: a placeholder subset, never used
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

std::vector<cv::Point> NearestPixels(const std::vector<Eigen::Vector2d>& anchors) {
  std::vector<cv::Point> out;
  out.reserve(anchors.size());
  for (const Eigen::Vector2d& a : anchors) out.push_back(Nearest(a));
  return out;
}

std::vector<Eigen::Vector2d> AsAnchors(const std::vector<cv::Point>& centres) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(centres.size());
  for (const cv::Point& c : centres) out.emplace_back(c.x, c.y);
  return out;
}

}  // namespace

CameraTracks::CameraTracks(const cv::Mat& reference, std::vector<cv::Point> centres,
                           const TrackOptions& options, int search_px, int reference_frame)
    : CameraTracks(reference, AsAnchors(centres), options, search_px, reference_frame) {}

CameraTracks::CameraTracks(const cv::Mat& reference, const std::vector<Eigen::Vector2d>& anchors,
                           const TrackOptions& options, int search_px, int reference_frame)
    : options_(options), search_px_(search_px) {
  TrackChain chain;
  chain.reference_frame = reference_frame;
  chain.anchors = anchors;
  chain.sigma_px.assign(anchors.size(), Eigen::Vector2d::Zero());
  SetChain(reference, std::move(chain));
}

void CameraTracks::SetChain(const cv::Mat& image, TrackChain chain) {
  if (reference_ && chain.anchors.size() != reference_->size()) {
    throw Error(fmt::format("tracking chain: {} points given, {} expected", chain.anchors.size(),
                            reference_->size()));
  }
  chain.sigma_px.resize(chain.anchors.size(), Eigen::Vector2d::Zero());
  reference_ =
      std::make_shared<const ReferenceSubsets>(image, NearestPixels(chain.anchors), options_);
  chain_ = std::move(chain);
  last_good_.assign(chain_.anchors.size(), SubsetWarp{});
  last_sigma_.assign(chain_.anchors.size(), Eigen::Vector2d::Zero());
}

void CameraTracks::set_seeds(std::vector<SubsetWarp> seeds) {
  if (seeds.size() != last_good_.size()) {
    throw Error(fmt::format("tracking seeds: {} points given, {} expected", seeds.size(),
                            last_good_.size()));
  }
  last_good_ = std::move(seeds);
}

void CameraTracks::set_last_sigma_px(std::vector<Eigen::Vector2d> sigma) {
  if (sigma.size() != last_sigma_.size()) {
    throw Error(fmt::format("tracking sigmas: {} points given, {} expected", sigma.size(),
                            last_sigma_.size()));
  }
  last_sigma_ = std::move(sigma);
}

Eigen::Vector2d CameraTracks::Position(std::size_t i, const SubsetWarp& w) const {
  const cv::Point c = reference_->centre(i);
  const Eigen::Vector2d d = chain_.anchors[i] - Eigen::Vector2d(c.x, c.y);
  return {c.x + w.u + (1. + w.ux) * d.x() + w.uy * d.y(),
          c.y + w.v + w.vx * d.x() + (1. + w.vy) * d.y()};
}

void CameraTracks::Rebase(const cv::Mat& image, int frame) {
  TrackChain next;
  next.reference_frame = frame;
  next.anchors.resize(chain_.anchors.size());
  next.sigma_px.resize(chain_.anchors.size());
  for (std::size_t i = 0; i < chain_.anchors.size(); ++i) {
    const bool followed = last_sigma_[i].allFinite() && chain_.anchors[i].allFinite();
    next.anchors[i] = followed ? Position(i, last_good_[i]) : Eigen::Vector2d(kNaN, kNaN);
    next.sigma_px[i] = followed ? last_sigma_[i] : Eigen::Vector2d::Zero();
  }
  SetChain(image, std::move(next));
}

cv::Rect CameraTracks::Region() const {
  // A subset reaches 2r from its centre under the folds IC-GN allows, is searched for within
  // search_px of its seed, and a neighbour's start may put it a few px beyond.
  const int reach = 2 * options_.subset_radius + search_px_ + 8;
  cv::Rect box;
  for (std::size_t k = 0; k < last_good_.size(); ++k) {
    if (!chain_.anchors[k].allFinite() || reference_->usable(k) != TrackStatus::kOk) continue;
    const cv::Point c = reference_->centre(k);
    const cv::Rect around(static_cast<int>(std::floor(c.x + last_good_[k].u)) - reach,
                          static_cast<int>(std::floor(c.y + last_good_[k].v)) - reach,
                          2 * reach + 1, 2 * reach + 1);
    box = box.empty() ? around : (box | around);
  }
  return box;
}

CameraTrackFrame CameraTracks::Next(int frame, const cv::Mat& image) {
  const SubsetTracker tracker(*reference_, image, true, Region());
  CameraTrackFrame out;
  out.frame = frame;
  out.points.resize(reference_->size());
  std::vector<bool> follow(reference_->size());
  for (std::size_t k = 0; k < follow.size(); ++k) {
    follow[k] = chain_.anchors[k].allFinite();
    if (!follow[k]) out.points[k].status = TrackStatus::kDropped;
  }
  const StartCounts counts =
      TrackFromStarts(tracker, *reference_, last_good_, follow, search_px_, out.points);
  out.from_neighbours = counts.from_neighbours;
  out.searched = counts.searched;
  for (const TrackedPoint& p : out.points) out.iterations += p.iterations;
  std::vector<double> zncc;
  for (std::size_t k = 0; k < out.points.size(); ++k) {
    TrackedPoint& p = out.points[k];
    if (!p.ok()) {
      last_sigma_[k] = {kNaN, kNaN};
      ++out.lost;
      continue;
    }
    p.sigma_u_px = std::hypot(p.sigma_u_px, chain_.sigma_px[k].x());
    p.sigma_v_px = std::hypot(p.sigma_v_px, chain_.sigma_px[k].y());
    last_good_[k] = p.warp;
    last_sigma_[k] = {p.sigma_u_px, p.sigma_v_px};
    zncc.push_back(p.zncc);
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
