// Stage 2 of processing: cloud filters: voxel-grid downsampling (the centroid per voxel, as
// PCL's VoxelGrid, O(n) with voxel_index.h), then an outlier test on the downsampled cloud,
// then optional MLS smoothing (PCL).
#pragma once

#include <Eigen/Core>

#include <array>
#include <span>
#include <string>
#include <vector>

#include "core/util/options.h"

namespace tubescope {

// The outlier test after the voxel grid:
//  * grid: a point is kept when at least `grid_min_neighbours` other points lie in the
//    3 x 3 x 3 voxels around it (a surface sampled at the voxel size has 3 (a corner) to 8 or
//    more; a stray stereo match none or one), O(n), ~5 ms per pair;
//  * sor: PCL's statistical outlier removal (k nearest neighbours, mean + k sigma), ~0.5 s per
//    pair;
//  * none.
enum class OutlierTest { kGrid, kSor, kNone };
constexpr std::array<NamedValue<OutlierTest>, 3> Names(OutlierTest) {
  return {{{OutlierTest::kGrid, "grid"}, {OutlierTest::kSor, "sor"}, {OutlierTest::kNone, "none"}}};
}

struct FilterOptions {
  double voxel_mm = 1.5;  // voxel grid leaf size; 0 = keep every point
  OutlierTest outlier = OutlierTest::kGrid;
  int grid_min_neighbours = 3;  // grid: fewer other points in the 27 voxels around = outlier
  int sor_neighbours = 20;      // sor: k nearest neighbours; 0 = off
  // ... points whose mean neighbour distance is beyond mean + this * sigma go
  double sor_stddev = 1.0;
  // Moving least squares smoothing (PCL, 2nd-order polynomial) within this radius, after the
  // outlier removal; 0 = off (docs/decisions.md, "Filters").
  double smooth_radius_mm = 0.;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("voxel_mm", s.voxel_mm);
    v("outlier", s.outlier);
    v("grid_min_neighbours", s.grid_min_neighbours);
    v("sor_neighbours", s.sor_neighbours);
    v("sor_stddev", s.sor_stddev);
    v("smooth_radius_mm", s.smooth_radius_mm);
  }
  void Check() const;
};

struct FilterResult {
  std::vector<Eigen::Vector3f> points;
  // Each kept point's sigma (as `sigma` given to FilterCloud; a voxel's centroid of n points
  // sqrt(sum sigma^2) / n); empty without `sigma`, after "sor" (PCL's filter: not tracked) and
  // after smoothing (new points).
  std::vector<float> sigma;
  std::size_t input = 0, after_voxel = 0, after_sor = 0, after_smoothing = 0;
};

// Voxel grid first: the outlier test and smoothing see the downsampled cloud only. `sigma`
// (one per point, or empty): carried to the kept points.
FilterResult FilterCloud(const std::vector<Eigen::Vector3f>& points,
                         const FilterOptions& options = {}, std::span<const float> sigma = {});

}  // namespace tubescope
