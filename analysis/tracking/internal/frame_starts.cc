#include "analysis/tracking/internal/frame_starts.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <optional>

namespace tubescope {
namespace {

// The cells' size and how far (px of the reference image) a followed point's motion is carried
// to a neighbour; how many followed neighbours a step-3 start needs.
constexpr int kCellPx = 48;
constexpr std::size_t kMinNeighbours = 3;

double Median(std::vector<double>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::array<double, 6> AsArray(const SubsetWarp& w) { return {w.u, w.v, w.ux, w.uy, w.vx, w.vy}; }

// The reference subsets' centres in square cells of kCellPx.
class Cells {
 public:
  explicit Cells(const ReferenceSubsets& reference) : reference_(reference) {
    for (std::size_t k = 0; k < reference.size(); ++k) {
      cols_ = std::max(cols_, Col(reference.centre(k)) + 1);
      rows_ = std::max(rows_, Row(reference.centre(k)) + 1);
    }
    cells_.resize(static_cast<std::size_t>(cols_ * rows_));
    for (std::size_t k = 0; k < reference.size(); ++k) cells_[Cell(k)].push_back(k);
  }
  std::size_t size() const { return cells_.size(); }
  std::size_t Cell(std::size_t k) const {
    const cv::Point c = reference_.centre(k);
    return static_cast<std::size_t>(Row(c) * cols_ + Col(c));
  }
  // Per cell, the point of `candidate` nearest its centre (none: SIZE_MAX).
  std::vector<std::size_t> Pilots(const std::vector<bool>& candidate) const;
  // The component-wise median over the points j within kCellPx of point k that `use` accepts
  // of `value(j, d)` (d: k's centre minus j's); nullopt with fewer than `least`.
  template <class Use, class Value>
  std::optional<std::array<double, 6>> Median6(std::size_t k, std::size_t least, const Use& use,
                                               const Value& value) const {
    const cv::Point c = reference_.centre(k);
    thread_local std::array<std::vector<double>, 6> v;
    for (auto& x : v) x.clear();
    for (int cy = Row(c) - 1; cy <= Row(c) + 1; ++cy) {
      for (int cx = Col(c) - 1; cx <= Col(c) + 1; ++cx) {
        if (cx < 0 || cy < 0 || cx >= cols_ || cy >= rows_) continue;
        for (std::size_t j : cells_[static_cast<std::size_t>(cy * cols_ + cx)]) {
          const cv::Point d = c - reference_.centre(j);
          if (!use(j) || d.x * d.x + d.y * d.y > kCellPx * kCellPx) continue;
          const std::array<double, 6> a = value(j, d);
          for (int i = 0; i < 6; ++i) v[i].push_back(a[i]);
        }
      }
    }
    if (v[0].size() < std::max<std::size_t>(least, 1)) return std::nullopt;
    std::array<double, 6> m;
    for (int i = 0; i < 6; ++i) m[i] = Median(v[i]);
    return m;
  }

 private:
  static int Col(const cv::Point& c) { return std::max(c.x, 0) / kCellPx; }
  static int Row(const cv::Point& c) { return std::max(c.y, 0) / kCellPx; }
  const ReferenceSubsets& reference_;
  int cols_ = 1, rows_ = 1;
  std::vector<std::vector<std::size_t>> cells_;
};

std::vector<std::size_t> Cells::Pilots(const std::vector<bool>& candidate) const {
  std::vector<std::size_t> best(cells_.size(), SIZE_MAX);
  std::vector<int> distance(cells_.size(), 0);
  for (std::size_t k = 0; k < candidate.size(); ++k) {
    if (!candidate[k]) continue;
    const cv::Point c = reference_.centre(k);
    const int dx = std::max(c.x, 0) % kCellPx - kCellPx / 2;
    const int dy = std::max(c.y, 0) % kCellPx - kCellPx / 2;
    const std::size_t cell = Cell(k);
    if (best[cell] == SIZE_MAX || dx * dx + dy * dy < distance[cell]) {
      best[cell] = k;
      distance[cell] = dx * dx + dy * dy;
    }
  }
  return best;
}

SubsetWarp AsWarp(const std::array<double, 6>& a) { return {a[0], a[1], a[2], a[3], a[4], a[5]}; }

// Runs `attempt(k)` for each of `ks` in parallel, adding the point's earlier iterations.
template <class Attempt>
void TryAll(const std::vector<std::size_t>& ks, std::vector<TrackedPoint>& points,
            const Attempt& attempt) {
  cv::parallel_for_(cv::Range(0, static_cast<int>(ks.size())), [&](const cv::Range& r) {
    for (int j = r.start; j < r.end; ++j) {
      const std::size_t k = ks[static_cast<std::size_t>(j)];
      const int before = points[k].iterations;
      points[k] = attempt(k);
      points[k].iterations += before;
    }
  });
}

struct Pending {
  std::size_t k = 0;
  bool neighbours_tried = false, searched = false;
};

// Step 3 for the points of `retry`.
void Recover(const SubsetTracker& tracker, const Cells& cells, const std::vector<SubsetWarp>& seeds,
             const std::vector<std::size_t>& retry, int search_px,
             std::vector<TrackedPoint>& points, StartCounts& counts) {
  std::vector<Pending> pending;
  for (std::size_t k : retry) pending.push_back({k});
  std::vector<std::optional<SubsetWarp>> start(points.size());
  const auto followed = [&](std::size_t j) { return points[j].ok(); };
  const auto carried = [&](std::size_t j, const cv::Point& d) {
    const SubsetWarp& w = points[j].warp;
    return std::array<double, 6>{
        w.u + w.ux * d.x + w.uy * d.y, w.v + w.vx * d.x + w.vy * d.y, w.ux, w.uy, w.vx, w.vy};
  };
  while (!pending.empty()) {
    std::vector<std::size_t> from_neighbours, search;
    for (Pending& p : pending) {
      if (p.neighbours_tried) continue;
      const auto m = cells.Median6(p.k, kMinNeighbours, followed, carried);
      if (!m) continue;
      start[p.k] = AsWarp(*m);
      p.neighbours_tried = true;
      from_neighbours.push_back(p.k);
    }
    if (from_neighbours.empty()) {  // one point per cell, searched for
      std::vector<bool> taken(cells.size(), false);
      for (Pending& p : pending) {
        const std::size_t cell = cells.Cell(p.k);
        if (p.searched || taken[cell]) continue;
        taken[cell] = p.searched = true;
        search.push_back(p.k);
      }
      if (search.empty()) break;
    }
    counts.from_neighbours += static_cast<int>(from_neighbours.size());
    counts.searched += static_cast<int>(search.size());
    TryAll(from_neighbours, points, [&](std::size_t k) { return tracker.Track(k, *start[k]); });
    TryAll(search, points, [&](std::size_t k) { return tracker.Find(k, seeds[k], search_px); });
    std::erase_if(pending, [&](const Pending& p) { return points[p.k].ok(); });
  }
  std::vector<std::size_t> last;  // searched for from their neighbours' start, else their seed
  for (const Pending& p : pending) {
    if (!p.searched) last.push_back(p.k);
  }
  counts.searched += static_cast<int>(last.size());
  TryAll(last, points, [&](std::size_t k) {
    return tracker.Find(k, start[k] ? *start[k] : seeds[k], search_px);
  });
}

}  // namespace

StartCounts TrackFromStarts(const SubsetTracker& tracker, const ReferenceSubsets& reference,
                            const std::vector<SubsetWarp>& seeds, const std::vector<bool>& follow,
                            int search_px, std::vector<TrackedPoint>& points) {
  StartCounts counts;
  const Cells cells(reference);
  std::vector<bool> candidate(follow.size());
  for (std::size_t k = 0; k < follow.size(); ++k) {
    candidate[k] = follow[k] && reference.usable(k) == TrackStatus::kOk;
  }
  std::vector<std::size_t> pilots;
  std::vector<bool> is_pilot(follow.size(), false);
  for (std::size_t k : cells.Pilots(candidate)) {
    if (k != SIZE_MAX) pilots.push_back(k), is_pilot[k] = true;
  }
  counts.pilots = static_cast<int>(pilots.size());
  TryAll(pilots, points, [&](std::size_t k) { return tracker.Track(k, seeds[k], search_px); });
  for (std::size_t k : pilots) counts.searched += points[k].searched;
  // The others: their seeds moved as the followed pilots near them moved.
  const auto pilot_followed = [&](std::size_t j) { return is_pilot[j] && points[j].ok(); };
  const auto moved = [&](std::size_t j, const cv::Point&) {
    const std::array<double, 6> now = AsArray(points[j].warp), then = AsArray(seeds[j]);
    std::array<double, 6> d;
    for (int i = 0; i < 6; ++i) d[i] = now[i] - then[i];
    return d;
  };
  std::vector<std::size_t> rest;
  for (std::size_t k = 0; k < follow.size(); ++k) {
    if (follow[k] && !is_pilot[k]) rest.push_back(k);
  }
  TryAll(rest, points, [&](std::size_t k) {
    const auto d = cells.Median6(k, 1, pilot_followed, moved);
    if (!d) return tracker.Track(k, seeds[k]);
    std::array<double, 6> s = AsArray(seeds[k]);
    for (int i = 0; i < 6; ++i) s[i] += (*d)[i];
    return tracker.Track(k, AsWarp(s));
  });
  std::vector<std::size_t> retry;
  for (std::size_t k = 0; k < follow.size(); ++k) {
    if (candidate[k] && !points[k].ok()) retry.push_back(k);
  }
  Recover(tracker, cells, seeds, retry, search_px, points, counts);
  return counts;
}

}  // namespace tubescope
