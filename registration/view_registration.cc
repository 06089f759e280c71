#include "registration/view_registration.h"

#include <Eigen/Geometry>

#include <cmath>

#include <fmt/core.h>

#include "calibration/board_detection.h"
#include "core/util/error.h"

namespace tubescope {

namespace {

// The XYZ image at a subpixel position (bilinear over the 4 neighbours, all needed).
bool SampleXyz(const cv::Mat& xyz, const cv::Point2f& at, Eigen::Vector3f* out) {
  const int x0 = static_cast<int>(std::floor(at.x)), y0 = static_cast<int>(std::floor(at.y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= xyz.cols || y0 + 1 >= xyz.rows) return false;
  const float fx = at.x - static_cast<float>(x0), fy = at.y - static_cast<float>(y0);
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  for (int dy = 0; dy <= 1; ++dy) {
    for (int dx = 0; dx <= 1; ++dx) {
      const cv::Vec3f p = xyz.at<cv::Vec3f>(y0 + dy, x0 + dx);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return false;
      const float w = (dx ? fx : 1.f - fx) * (dy ? fy : 1.f - fy);
      sum += w * Eigen::Vector3f(p[0], p[1], p[2]);
    }
  }
  *out = sum;
  return true;
}

}  // namespace

BoardInView BoardPoseFromXyz(const cv::Mat& image, const cv::Mat& xyz, const Board& board) {
  BoardInView out;
  const Detection d = DetectBoard(image, board);
  if (!d.ok) {
    out.message = d.message;
    return out;
  }
  const std::vector<cv::Point3f> object = DetectedObjectPoints(d, board);
  Cloud model, seen;
  Matches m;
  for (std::size_t k = 0; k < d.points.size(); ++k) {
    Eigen::Vector3f p;
    if (!SampleXyz(xyz, d.points[k], &p)) continue;
    m.emplace_back(static_cast<int>(seen.size()), static_cast<int>(model.size()));
    seen.push_back(p);
    model.emplace_back(object[k].x, object[k].y, object[k].z);
  }
  if (m.size() < 4) {
    out.message = fmt::format("board found but only {} of its points have a 3D point", m.size());
    return out;
  }
  out.T_view_board = RigidFromMatches(m, seen, model);
  double sum = 0.;
  const Cloud moved = Transformed(model, out.T_view_board);
  for (std::size_t k = 0; k < moved.size(); ++k) sum += (moved[k] - seen[k]).squaredNorm();
  out.points = static_cast<int>(m.size());
  out.rms_mm = std::sqrt(sum / static_cast<double>(m.size()));
  out.ok = true;
  return out;
}

void ViewRegistrationOptions::Check() const {
  options::CheckWithin("features", features);
  options::ExpectPositive("ransac_threshold_mm", ransac_threshold_mm);
  options::ExpectInRange("ransac_iterations", ransac_iterations, 1, 100000000);
  options::CheckWithin("loop", loop);
  if (object_box) {
    options::Expect(
        (object_box->first.array() < object_box->second.array()).all(), "object_box",
        fmt::format("[{} {} {}] .. [{} {} {}]", object_box->first.x(), object_box->first.y(),
                    object_box->first.z(), object_box->second.x(), object_box->second.y(),
                    object_box->second.z()),
        "a box with min < max on every axis");
  }
}

namespace {

// Each consecutive pair of views (and the last and the first for a closed loop) linked by
// reciprocal feature matches and RANSAC: the link's statistics in out.links, its inliers in the
// graph; returns each consecutive link's T_from_to (identity where a board, or the optional
// closing link, stands in for a link without enough inliers). Error naming the views where the
// chain breaks.
std::vector<Eigen::Isometry3d> LinkViews(const std::vector<ViewImage>& views,
                                         const std::vector<FeatureCloud>& features,
                                         const ViewRegistrationOptions& o, MultiView& graph,
                                         ViewRegistration& out) {
  const int n = static_cast<int>(views.size());
  const auto has_board = [&](int v) {
    return o.board && out.boards[static_cast<std::size_t>(v)].ok;
  };
  std::vector<Eigen::Isometry3d> pair_T;
  const int links = o.closed_loop && n > 2 ? n : n - 1;
  for (int i = 0; i < links; ++i) {
    const int j = (i + 1) % n;
    const Matches all = MatchReciprocal(features[i], features[j]);
    Eigen::Isometry3d T_ransac;
    const Matches inliers = RejectRansac(all, features[i].points, features[j].points,
                                         o.ransac_threshold_mm, o.ransac_iterations, &T_ransac);
    ViewLinkStats report{i, j, static_cast<int>(all.size()), static_cast<int>(inliers.size()), 0.};
    if (inliers.size() < 3) {
      out.links.push_back(report);
      if (j == 0 || has_board(j)) {  // the closing link is optional; a board gives the pose
        pair_T.push_back(Eigen::Isometry3d::Identity());
        continue;
      }
      throw Error(
          fmt::format("views {} and {}: {} reciprocal matches, {} agree with one rigid "
                      "motion; the chain of views breaks here (too little overlap or "
                      "texture?)",
                      views[i].name, views[j].name, all.size(), inliers.size()));
    }
    const Eigen::Isometry3d T = RigidFromMatches(inliers, features[i].points, features[j].points);
    double sum = 0.;
    for (const auto& [a, b] : inliers) {
      const Eigen::Vector3d q = T * features[j].points[b].cast<double>();
      sum += (q - features[i].points[a].cast<double>()).squaredNorm();
    }
    report.inlier_rms_mm = std::sqrt(sum / static_cast<double>(inliers.size()));
    out.links.push_back(report);
    if (j != 0) pair_T.push_back(T);
    graph.links.push_back({i, j, inliers});
  }
  return pair_T;
}

// Keeps the matches on the object: both points inside the box in the model frame.
void KeepMatchesInBox(const std::pair<Eigen::Vector3f, Eigen::Vector3f>& box,
                      const std::vector<Eigen::Isometry3d>& T_model_view, MultiView& graph) {
  const Eigen::Vector3f lo = box.first, hi = box.second;
  const auto inside = [&](int v, int index) {
    const Eigen::Vector3f p = Transformed({graph.views[v][index]}, T_model_view[v])[0];
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  };
  for (ViewLink& l : graph.links) {
    std::erase_if(l.matches, [&](const auto& ab) {
      return !inside(l.from, ab.first) || !inside(l.to, ab.second);
    });
  }
}

}  // namespace

ViewRegistration RegisterViews(const std::vector<ViewImage>& views,
                               const ViewRegistrationOptions& o) {
  o.Check();
  const int n = static_cast<int>(views.size());
  if (n < 2) throw Error("view registration needs at least 2 views");
  std::vector<FeatureCloud> features;
  for (const ViewImage& v : views) features.push_back(ExtractFeatures(v.image, v.xyz, o.features));
  MultiView graph;
  for (const FeatureCloud& f : features) graph.views.push_back(f.points);
  ViewRegistration out;
  if (o.board) {
    for (const ViewImage& v : views)
      out.boards.push_back(BoardPoseFromXyz(v.image, v.xyz, *o.board));
  }
  const std::vector<Eigen::Isometry3d> pair_T = LinkViews(views, features, o, graph, out);
  // Initial poses: the board's where it is seen (model frame = board frame), else chained.
  for (int v = 0; v < n; ++v) {
    if (o.board && out.boards[static_cast<std::size_t>(v)].ok) {
      out.T_model_view_chained.push_back(
          out.boards[static_cast<std::size_t>(v)].T_view_board.inverse());
    } else if (v == 0) {
      out.T_model_view_chained.push_back(Eigen::Isometry3d::Identity());
    } else {
      out.T_model_view_chained.push_back(out.T_model_view_chained.back() *
                                         pair_T[static_cast<std::size_t>(v - 1)]);
    }
  }
  if (o.object_box) KeepMatchesInBox(*o.object_box, out.T_model_view_chained, graph);
  graph.T_global_view = out.T_model_view_chained;
  out.match_rms_chained_mm = MatchRms(graph, out.T_model_view_chained);
  out.T_model_view = out.T_model_view_chained;
  if (o.refine) {
    const LoopResult r = RefineViews(graph, o.loop);
    out.T_model_view = r.T_global_view;
  }
  out.match_rms_mm = MatchRms(graph, out.T_model_view);
  return out;
}

}  // namespace tubescope
