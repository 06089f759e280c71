// Stage 2 of processing: cloud filters (PCL inside): voxel-grid downsampling and statistical
// outlier removal, each optional.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "core/options.h"

namespace tubescope {

struct FilterOptions {
  double voxel_mm = 1.5;    // voxel grid leaf size; 0 = keep every point
  int sor_neighbours = 20;  // statistical outlier removal: k nearest neighbours; 0 = off
  // ... points whose mean neighbour distance is beyond mean + this * sigma go
  double sor_stddev = 1.0;
  // Moving least squares smoothing (PCL, 2nd-order polynomial) within this radius, after the
  // outlier removal; 0 = off (default: the fits downstream average the noise already, and
  // MLS costs ~1 s per pair; docs/analysis.md has the comparison).
  double smooth_radius_mm = 0.;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("voxel_mm", s.voxel_mm);
    v("sor_neighbours", s.sor_neighbours);
    v("sor_stddev", s.sor_stddev);
    v("smooth_radius_mm", s.smooth_radius_mm);
  }
  void Check() const;
};

struct FilterResult {
  std::vector<Eigen::Vector3f> points;
  std::size_t input = 0, after_voxel = 0, after_sor = 0, after_smoothing = 0;
};

// Voxel grid first (SOR on 600k points costs ~5 s; on the downsampled cloud ~0.3 s).
FilterResult FilterCloud(const std::vector<Eigen::Vector3f>& points,
                         const FilterOptions& options = {});

}  // namespace tubescope
