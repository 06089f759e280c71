#include "registration/features.h"

#include <pcl/point_types.h>
#include <pcl/registration/correspondence_rejection_distance.h>
#include <pcl/registration/correspondence_rejection_sample_consensus.h>
#include <pcl/registration/transformation_estimation_svd.h>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include <cmath>

#include <fmt/core.h>

#include "core/util/error.h"

namespace tubescope {
namespace {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;

PclCloud::Ptr ToPcl(const Cloud& c) {
  auto out = pcl::make_shared<PclCloud>();
  out->reserve(c.size());
  for (const Eigen::Vector3f& p : c) out->push_back({p.x(), p.y(), p.z()});
  return out;
}

pcl::CorrespondencesPtr ToCorrespondences(const Matches& m) {
  auto c = pcl::make_shared<pcl::Correspondences>();
  for (const auto& [i, j] : m) c->emplace_back(j, i, 0.f);  // query = b (source), match = a
  return c;
}

Matches FromCorrespondences(const pcl::Correspondences& c) {
  Matches m;
  for (const pcl::Correspondence& x : c) m.emplace_back(x.index_match, x.index_query);
  return m;
}

// For each row of `query` the index of its nearest row in `train` (FLANN).
std::vector<int> Nearest(const cv::Mat& query, const cv::Mat& train, FeatureKind kind) {
  cv::Ptr<cv::DescriptorMatcher> matcher =
      kind == FeatureKind::kSift
          ? cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::KDTreeIndexParams>(4),
                                               cv::makePtr<cv::flann::SearchParams>(64))
          : cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::LshIndexParams>(12, 20, 2),
                                               cv::makePtr<cv::flann::SearchParams>(64));
  std::vector<cv::DMatch> found;
  matcher->match(query, train, found);
  std::vector<int> out(static_cast<std::size_t>(query.rows), -1);
  for (const cv::DMatch& d : found) out[static_cast<std::size_t>(d.queryIdx)] = d.trainIdx;
  return out;
}

}  // namespace

std::string ToString(FeatureKind k) { return k == FeatureKind::kSift ? "sift" : "orb"; }

FeatureKind ParseFeatureKind(const std::string& s) {
  if (s == "sift") return FeatureKind::kSift;
  if (s == "orb") return FeatureKind::kOrb;
  throw Error("unknown feature kind '" + s + "' (sift, orb)");
}

void FeatureOptions::Check() const {
  options::ExpectInRange("max_features", max_features, 1, 1000000);
}

FeatureCloud ExtractFeatures(const cv::Mat& image, const cv::Mat& xyz, const FeatureOptions& o) {
  o.Check();
  if (image.empty() || image.depth() != CV_8U) {
    throw Error("features: expected an 8-bit grey or colour image");
  }
  if (xyz.type() != CV_32FC3 || xyz.size() != image.size()) {
    throw Error(
        fmt::format("features: the XYZ image must be CV_32FC3 of the image's size "
                    "({}x{}), got {}x{}",
                    image.cols, image.rows, xyz.cols, xyz.rows));
  }
  cv::Ptr<cv::Feature2D> detector = o.kind == FeatureKind::kSift
                                        ? cv::Ptr<cv::Feature2D>(cv::SIFT::create(o.max_features))
                                        : cv::Ptr<cv::Feature2D>(cv::ORB::create(o.max_features));
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  detector->detectAndCompute(image, cv::noArray(), keypoints, descriptors);
  FeatureCloud out;
  out.kind = o.kind;
  out.detected = static_cast<int>(keypoints.size());
  for (std::size_t k = 0; k < keypoints.size(); ++k) {
    const int x = static_cast<int>(std::lround(keypoints[k].pt.x)),
              y = static_cast<int>(std::lround(keypoints[k].pt.y));
    if (x < 0 || y < 0 || x >= xyz.cols || y >= xyz.rows) continue;
    const cv::Vec3f p = xyz.at<cv::Vec3f>(y, x);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
    out.points.emplace_back(p[0], p[1], p[2]);
    out.pixels.emplace_back(keypoints[k].pt.x, keypoints[k].pt.y);
    out.descriptors.push_back(descriptors.row(static_cast<int>(k)));
  }
  return out;
}

Matches MatchReciprocal(const FeatureCloud& a, const FeatureCloud& b) {
  if (a.kind != b.kind) throw Error("features: cannot match SIFT against ORB descriptors");
  Matches out;
  if (a.descriptors.rows < 2 || b.descriptors.rows < 2) return out;
  const std::vector<int> ab = Nearest(a.descriptors, b.descriptors, a.kind),
                         ba = Nearest(b.descriptors, a.descriptors, a.kind);
  for (int i = 0; i < static_cast<int>(ab.size()); ++i) {
    const int j = ab[static_cast<std::size_t>(i)];
    if (j >= 0 && ba[static_cast<std::size_t>(j)] == i) out.emplace_back(i, j);
  }
  return out;
}

Matches RejectByDistance(const Matches& m, const Cloud& a, const Cloud& b,
                         const Eigen::Isometry3d& T_a_b, double max_mm) {
  pcl::registration::CorrespondenceRejectorDistance rejector;
  rejector.setInputSource<pcl::PointXYZ>(ToPcl(Transformed(b, T_a_b)));
  rejector.setInputTarget<pcl::PointXYZ>(ToPcl(a));
  rejector.setMaximumDistance(static_cast<float>(max_mm));
  pcl::Correspondences kept;
  rejector.getRemainingCorrespondences(*ToCorrespondences(m), kept);
  return FromCorrespondences(kept);
}

Matches RejectRansac(const Matches& m, const Cloud& a, const Cloud& b, double threshold_mm,
                     int iterations, Eigen::Isometry3d* T_a_b) {
  *T_a_b = Eigen::Isometry3d::Identity();
  if (m.size() < 3) return {};
  pcl::registration::CorrespondenceRejectorSampleConsensus<pcl::PointXYZ> rejector;
  rejector.setInputSource(ToPcl(b));
  rejector.setInputTarget(ToPcl(a));
  rejector.setInlierThreshold(threshold_mm);
  rejector.setMaximumIterations(iterations);
  rejector.setRefineModel(false);
  pcl::Correspondences kept;
  rejector.getRemainingCorrespondences(*ToCorrespondences(m), kept);
  *T_a_b = Eigen::Isometry3d(Eigen::Matrix4d(rejector.getBestTransformation().cast<double>()));
  return FromCorrespondences(kept);
}

Eigen::Isometry3d RigidFromMatches(const Matches& m, const Cloud& a, const Cloud& b) {
  if (m.size() < 3) {
    throw Error(fmt::format("a rigid transform needs at least 3 matches, got {}", m.size()));
  }
  PclCloud pa, pb;
  for (const auto& [i, j] : m) {
    pa.push_back({a[i].x(), a[i].y(), a[i].z()});
    pb.push_back({b[j].x(), b[j].y(), b[j].z()});
  }
  pcl::registration::TransformationEstimationSVD<pcl::PointXYZ, pcl::PointXYZ> svd;
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  svd.estimateRigidTransformation(pb, pa, T);
  return Eigen::Isometry3d(Eigen::Matrix4d(T.cast<double>()));
}

}  // namespace tubescope
