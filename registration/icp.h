// Registration of a scan to a design cloud (seeds 000 and 001): ROI crop, the organized-cloud
// depth-edge thinning, ICP in several flavours (PCL), and the paper's per-region error: the
// design's bounding box split into N x N x N regions, the mean point of each region in both
// clouds, their X/Y/Z difference, regions missing in either cloud skipped.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>
#include "core/util/options.h"

namespace tubescope {

using Cloud = std::vector<Eigen::Vector3f>;

// Colour-assisted flavours (seed 001's best: "two-step data association relying on normal
// vectors and color"): pairs are the nearest neighbours in (x, y, z, w r, w g, w b), so a point
// pairs with a near point of its own colour; the step is point-to-point (colour) or
// point-to-plane (colour + normals). They need a colour per point in both clouds.
enum class IcpFlavour { kPointToPoint, kPointToPlane, kGeneralized, kColour, kColourNormals };
// "point-to-point", "point-to-plane", "generalized", "colour", "colour+normals"
std::string ToString(IcpFlavour f);
IcpFlavour ParseIcpFlavour(const std::string& s);  // throws Error listing the names
const std::vector<IcpFlavour>& AllIcpFlavours();
bool NeedsColour(IcpFlavour f);

using Colours = std::vector<Eigen::Vector3f>;  // r, g, b in 0..1, one per point

struct IcpOptions {
  IcpFlavour flavour = IcpFlavour::kPointToPlane;
  int max_iterations = 100;
  double max_correspondence_mm = 100.;    // pairs farther apart are not used
  double transformation_epsilon = 1e-10;  // stop when the step is below this (squared)...
  double relative_mse_epsilon = 1e-7;     // ... or the pairs' mean square error changes less
  int normal_neighbours = 16;             // for point-to-plane normals (on the design)
  double downsample_mm = 0.;      // voxel grid on both clouds first; 0 = none (colours averaged)
  double colour_weight_mm = 20.;  // colour flavours: mm of distance per unit of colour difference

  void Check() const;  // throws OptionError naming the field
};

struct IcpResult {
  bool ok = false;  // the criteria were met before max_iterations (PCL would also count
                    // running into the limit as converged)
  Eigen::Isometry3d T_design_scan = Eigen::Isometry3d::Identity();  // scan points -> design
  double rmse_mm = 0.;  // PCL's fitness score (mean squared distance of pairs) as RMS
  double seconds = 0.;
  int iterations = 0;
  std::size_t scan_points = 0, design_points = 0;
};

// `initial`: the starting guess of T_design_scan. The colour flavours need `scan_colours` and
// `design_colours` (one per point; Error otherwise); the others ignore them.
IcpResult AlignIcp(const Cloud& scan, const Cloud& design, const Eigen::Isometry3d& initial,
                   const IcpOptions& options = {}, const Colours& scan_colours = {},
                   const Colours& design_colours = {});

// x, y, z (mm) and rotations about x, y, z (degrees, applied X then Y then Z) -> a pose.
Eigen::Isometry3d PoseFromXyzAngles(double x, double y, double z, double rx_deg, double ry_deg,
                                    double rz_deg);

// T * p for every point (T_to_from: points given in `from`, returned in `to`).
Cloud Transformed(const Cloud& cloud, const Eigen::Isometry3d& T);
// Points inside the axis-aligned box; `colours` (one per point, or empty) are cropped in step.
Cloud CropBox(const Cloud& cloud, const Eigen::Vector3f& min, const Eigen::Vector3f& max,
              Colours* colours = nullptr);
// The object mask of seed 001: pixels of an organized cloud (CV_32FC3 XYZ image in the camera
// frame, NaN = no point) whose point lies inside a box given in the board frame, with
// T_board_cam the camera's pose in the board frame (e.g. PnP on the dual-circle board).
// CV_8U, 255 inside.
cv::Mat BoxMask(const cv::Mat& xyz, const Eigen::Isometry3d& T_board_cam,
                const Eigen::Vector3f& min, const Eigen::Vector3f& max);

// The seed's edge detector on an organized cloud (CV_32FC3 XYZ image, NaN = no point): a pixel
// is an edge when its depth (z) differs from one of its 3 x 3 neighbours by more than
// `threshold_mm` (200 mm in the paper). Returns the edge points.
Cloud DepthEdges(const cv::Mat& xyz, double threshold_mm);

struct RegionError {
  int ix = 0, iy = 0, iz = 0;
  int scan_points = 0, design_points = 0;
  Eigen::Vector3d mean_scan = Eigen::Vector3d::Zero(), mean_design = Eigen::Vector3d::Zero();
  Eigen::Vector3d error() const { return mean_scan - mean_design; }
};

struct RegionEvaluation {
  std::vector<RegionError> regions;  // regions with points in both clouds
  int skipped = 0;                   // regions with points in only one of them
  Eigen::Vector3d mean_abs_error_mm = Eigen::Vector3d::Zero();  // |X|, |Y|, |Z| averaged
  double mean_distance_mm = 0.;  // |mean_scan - mean_design| averaged
};

RegionEvaluation EvaluateRegions(const Cloud& aligned_scan, const Cloud& design, int divisions = 5);
// The regions as CSV (ix,iy,iz,scan_points,design_points,mean_scan_x,...,error_x,error_y,error_z).
std::string RegionsCsv(const RegionEvaluation& evaluation);

}  // namespace tubescope
