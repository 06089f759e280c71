// Multi-view model building (seed 001's pipeline without the board): views of one object, each
// an image with its XYZ image (an organized coloured cloud); SIFT/ORB features of consecutive
// views (and of the last and the first, for a closed loop) are matched reciprocally, RANSAC
// gives each pair's transform and its inlier matches, the chain of pair transforms gives the
// initial poses (view 0 = the model frame), and LUM (or ELCH) refines all poses at once on the
// inlier matches.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/record/rig.h"
#include "core/util/options.h"
#include "registration/features.h"
#include "registration/multiview.h"

namespace tubescope {

struct ViewImage {
  std::string name;
  cv::Mat image;  // 8-bit grey or BGR
  cv::Mat xyz;    // CV_32FC3, same size, NaN = no point
};

// The board's pose in a view from the 3D positions of its detected points (no intrinsics
// needed): the XYZ image at each detected point (bilinear), then the least-squares rigid motion
// from the board's own coordinates (SVD). For the dual-circle board either pattern is enough.
struct BoardInView {
  bool ok = false;
  Eigen::Isometry3d T_view_board = Eigen::Isometry3d::Identity();
  int points = 0;
  double rms_mm = 0.;   // fit residual
  std::string message;  // why not, when !ok
};
BoardInView BoardPoseFromXyz(const cv::Mat& image, const cv::Mat& xyz, const Board& board);

struct ViewRegistrationOptions {
  FeatureOptions features;
  double ransac_threshold_mm = 5.;
  int ransac_iterations = 5000;
  bool closed_loop = true;  // also link the last view to the first
  bool refine = true;       // run the loop closure after the chain
  LoopOptions loop;
  // seed 001's board: when set, a view's initial pose is the board's pose in it (the model
  // frame is then the board frame); views without the board are chained from their neighbour.
  std::optional<Board> board;
  // With a board: only matches whose points lie in this box (board frame) join the graph.
  std::optional<std::pair<Eigen::Vector3f, Eigen::Vector3f>> object_box;

  void Check() const;  // throws OptionError naming the field
};

struct ViewLinkStats {
  int from = 0, to = 0;
  int matches = 0, inliers = 0;
  double inlier_rms_mm = 0.;  // of the inliers under the pair's own transform
};

struct ViewRegistration {
  std::vector<Eigen::Isometry3d> T_model_view_chained;  // initial poses (board or pair chain)
  std::vector<BoardInView> boards;                      // per view, with options.board
  std::vector<Eigen::Isometry3d> T_model_view;          // after the loop closure (= chained without
                                                        // refine)
  std::vector<ViewLinkStats> links;
  double match_rms_chained_mm = 0., match_rms_mm = 0.;
};

// Throws Error naming the views when a consecutive pair has fewer than 3 inliers and the
// later view has no board pose either (the chain would break).
ViewRegistration RegisterViews(const std::vector<ViewImage>& views,
                               const ViewRegistrationOptions& options = {});

}  // namespace tubescope
