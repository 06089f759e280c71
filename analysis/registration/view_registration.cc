#include "analysis/registration/view_registration.h"

#include <cmath>

#include <fmt/core.h>

#include "core/error.h"

namespace tubescope {

ViewRegistration RegisterViews(const std::vector<ViewImage>& views,
                               const ViewRegistrationOptions& o) {
  const int n = static_cast<int>(views.size());
  if (n < 2) throw Error("view registration needs at least 2 views");
  std::vector<FeatureCloud> features;
  for (const ViewImage& v : views) features.push_back(ExtractFeatures(v.image, v.xyz, o.features));
  MultiView graph;
  for (const FeatureCloud& f : features) graph.views.push_back(f.points);
  ViewRegistration out;
  std::vector<Eigen::Matrix4d> pair_T;  // T_from_to of each consecutive link
  const int links = o.closed_loop && n > 2 ? n : n - 1;
  for (int i = 0; i < links; ++i) {
    const int j = (i + 1) % n;
    const Matches all = MatchReciprocal(features[i], features[j]);
    Eigen::Matrix4d T_ransac;
    const Matches inliers = RejectRansac(all, features[i].points, features[j].points,
                                         o.ransac_threshold_mm, o.ransac_iterations, &T_ransac);
    ViewLinkReport report{i, j, static_cast<int>(all.size()), static_cast<int>(inliers.size()), 0.};
    if (inliers.size() < 3) {
      if (j == 0) continue;  // the closing link is optional
      throw Error(
          fmt::format("views {} and {}: {} reciprocal matches, {} agree with one rigid "
                      "motion; the chain of views breaks here (too little overlap or "
                      "texture?)",
                      views[i].name, views[j].name, all.size(), inliers.size()));
    }
    const Eigen::Matrix4d T = RigidFromMatches(inliers, features[i].points, features[j].points);
    double sum = 0.;
    for (const auto& [a, b] : inliers) {
      const Eigen::Vector3d q =
          T.topLeftCorner<3, 3>() * features[j].points[b].cast<double>() + T.topRightCorner<3, 1>();
      sum += (q - features[i].points[a].cast<double>()).squaredNorm();
    }
    report.inlier_rms_mm = std::sqrt(sum / static_cast<double>(inliers.size()));
    out.links.push_back(report);
    if (j != 0) pair_T.push_back(T);
    graph.links.push_back({i, j, inliers});
  }
  out.chained.push_back(Eigen::Matrix4d::Identity());
  for (const Eigen::Matrix4d& T : pair_T) out.chained.push_back(out.chained.back() * T);
  graph.poses = out.chained;
  out.match_rms_chained_mm = MatchRms(graph, out.chained);
  out.poses = out.chained;
  if (o.refine) {
    const LoopResult r = RefineViews(graph, o.loop);
    out.poses = r.poses;
  }
  out.match_rms_mm = MatchRms(graph, out.poses);
  return out;
}

}  // namespace tubescope
