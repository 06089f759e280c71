#include "registration/icp.h"

#include <pcl/common/io.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_representation.h>
#include <pcl/point_types.h>
#include <pcl/registration/correspondence_estimation.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/icp_nl.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <tuple>

#include <fmt/core.h>

#include "core/util/error.h"

namespace tubescope {
namespace {

template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr Thinned(typename pcl::PointCloud<PointT>::Ptr c,
                                              double voxel) {
  if (voxel <= 0.) return c;
  pcl::VoxelGrid<PointT> grid;
  grid.setInputCloud(c);
  const float v = static_cast<float>(voxel);
  grid.setLeafSize(v, v, v);
  auto thin = pcl::make_shared<pcl::PointCloud<PointT>>();
  grid.filter(*thin);
  return thin;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPclXyz(const Cloud& c, double voxel) {
  auto out = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  out->reserve(c.size());
  for (const Eigen::Vector3f& p : c) out->push_back({p.x(), p.y(), p.z()});
  return Thinned<pcl::PointXYZ>(out, voxel);
}

using ColourPoint = pcl::PointXYZRGBNormal;

pcl::PointCloud<ColourPoint>::Ptr ToPclColour(const Cloud& c, const Colours& rgb, double voxel) {
  auto out = pcl::make_shared<pcl::PointCloud<ColourPoint>>();
  out->reserve(c.size());
  const auto byte = [](float v) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.f, 1.f) * 255.f));
  };
  for (std::size_t i = 0; i < c.size(); ++i) {
    ColourPoint p;
    p.getVector3fMap() = c[i];
    p.r = byte(rgb[i].x());
    p.g = byte(rgb[i].y());
    p.b = byte(rgb[i].z());
    out->push_back(p);
  }
  return Thinned<ColourPoint>(out, voxel);
}

// Nearest neighbours in (x, y, z, w r, w g, w b).
class XyzRgbRepresentation : public pcl::PointRepresentation<ColourPoint> {
 public:
  explicit XyzRgbRepresentation(float weight) : weight_(weight) { nr_dimensions_ = 6; }
  void copyToFloatArray(const ColourPoint& p, float* out) const override {
    out[0] = p.x;
    out[1] = p.y;
    out[2] = p.z;
    out[3] = weight_ * static_cast<float>(p.r) / 255.f;
    out[4] = weight_ * static_cast<float>(p.g) / 255.f;
    out[5] = weight_ * static_cast<float>(p.b) / 255.f;
  }

 private:
  float weight_;
};

template <typename PointT>
void EstimateNormals(const typename pcl::PointCloud<PointT>::Ptr& c, int k) {
  auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl::copyPointCloud(*c, *xyz);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(xyz);
  ne.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  ne.setKSearch(k);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  for (std::size_t i = 0; i < c->size(); ++i) {
    (*c)[i].normal_x = normals[i].normal_x;
    (*c)[i].normal_y = normals[i].normal_y;
    (*c)[i].normal_z = normals[i].normal_z;
    (*c)[i].curvature = normals[i].curvature;
  }
}

pcl::PointCloud<pcl::PointNormal>::Ptr WithNormals(const pcl::PointCloud<pcl::PointXYZ>::Ptr& c,
                                                   int k) {
  auto out = pcl::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  pcl::copyPointCloud(*c, *out);
  EstimateNormals<pcl::PointNormal>(out, k);
  return out;
}

// PCL's registrations keep their iteration count protected.
template <typename Base>
struct Counted : Base {
  int iterations() const { return this->nr_iterations_; }
};

// Runs a configured PCL registration; returns the transform, sets ok (converged) and fitness.
template <typename Icp, typename CloudPtr>
Eigen::Matrix4f Run(Icp& icp, const CloudPtr& src, const CloudPtr& dst, const IcpOptions& o,
                    const Eigen::Matrix4f& guess, IcpResult* r, double* fitness) {
  icp.setInputSource(src);
  icp.setInputTarget(dst);
  icp.setMaximumIterations(o.max_iterations);
  icp.setMaxCorrespondenceDistance(o.max_correspondence_mm);
  icp.setTransformationEpsilon(o.transformation_epsilon);
  icp.setEuclideanFitnessEpsilon(o.relative_mse_epsilon);  // PCL: the relative MSE change
  typename CloudPtr::element_type out;
  icp.align(out, guess);
  // PCL counts reaching the iteration limit as converged; we do not.
  r->iterations = icp.iterations();
  r->ok = icp.hasConverged() && r->iterations < o.max_iterations;
  *fitness = icp.getFitnessScore(o.max_correspondence_mm);
  return icp.getFinalTransformation();
}

}  // namespace

std::string ToString(IcpFlavour f) {
  switch (f) {
    case IcpFlavour::kPointToPoint:
      return "point-to-point";
    case IcpFlavour::kPointToPlane:
      return "point-to-plane";
    case IcpFlavour::kGeneralized:
      return "generalized";
    case IcpFlavour::kColour:
      return "colour";
    case IcpFlavour::kColourNormals:
      return "colour+normals";
  }
  return "?";
}

const std::vector<IcpFlavour>& AllIcpFlavours() {
  static const std::vector<IcpFlavour> all = {IcpFlavour::kPointToPoint, IcpFlavour::kPointToPlane,
                                              IcpFlavour::kGeneralized, IcpFlavour::kColour,
                                              IcpFlavour::kColourNormals};
  return all;
}

bool NeedsColour(IcpFlavour f) {
  return f == IcpFlavour::kColour || f == IcpFlavour::kColourNormals;
}

IcpFlavour ParseIcpFlavour(const std::string& s) {
  std::string names;
  for (IcpFlavour f : AllIcpFlavours()) {
    if (s == ToString(f)) return f;
    names += (names.empty() ? "" : ", ") + ToString(f);
  }
  throw Error("unknown ICP flavour '" + s + "' (" + names + ")");
}

void IcpOptions::Check() const {
  options::ExpectInRange("max_iterations", max_iterations, 1, 1000000);
  options::ExpectPositive("max_correspondence_mm", max_correspondence_mm);
  options::ExpectNonNegative("transformation_epsilon", transformation_epsilon);
  options::ExpectNonNegative("relative_mse_epsilon", relative_mse_epsilon);
  options::ExpectInRange("normal_neighbours", normal_neighbours, 3, 1000);
  options::ExpectNonNegative("downsample_mm", downsample_mm);
  options::ExpectNonNegative("colour_weight_mm", colour_weight_mm);
}

IcpResult AlignIcp(const Cloud& scan, const Cloud& design, const Eigen::Isometry3d& initial,
                   const IcpOptions& o, const Colours& scan_rgb, const Colours& design_rgb) {
  o.Check();
  if (scan.size() < 10 || design.size() < 10) {
    throw Error(fmt::format("ICP needs at least 10 points in each cloud (scan {}, design {})",
                            scan.size(), design.size()));
  }
  if (NeedsColour(o.flavour)) {
    if (scan_rgb.size() != scan.size()) {
      throw Error(fmt::format("ICP flavour {} needs a colour for every scan point ({} points, {})",
                              ToString(o.flavour), scan.size(),
                              scan_rgb.empty() ? std::string("no colours")
                                               : std::to_string(scan_rgb.size()) + " colours"));
    }
    if (design_rgb.size() != design.size()) {
      throw Error(
          fmt::format("ICP flavour {} needs a colour for every design point ({} points, {})",
                      ToString(o.flavour), design.size(),
                      !design_rgb.empty() ? std::to_string(design_rgb.size()) + " colours"
                                          : std::string("no colours")));
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  IcpResult r;
  const Eigen::Matrix4f guess = initial.matrix().cast<float>();
  Eigen::Matrix4f T = guess;
  double fitness = 0.;
  if (NeedsColour(o.flavour)) {
    const auto src = ToPclColour(scan, scan_rgb, o.downsample_mm),
               dst = ToPclColour(design, design_rgb, o.downsample_mm);
    r.scan_points = src->size();
    r.design_points = dst->size();
    auto ce = pcl::make_shared<
        pcl::registration::CorrespondenceEstimation<ColourPoint, ColourPoint, float>>();
    ce->setPointRepresentation(
        pcl::make_shared<XyzRgbRepresentation>(static_cast<float>(o.colour_weight_mm)));
    if (o.flavour == IcpFlavour::kColour) {
      Counted<pcl::IterativeClosestPoint<ColourPoint, ColourPoint>> icp;
      icp.setCorrespondenceEstimation(ce);
      T = Run(icp, src, dst, o, guess, &r, &fitness);
    } else {
      EstimateNormals<ColourPoint>(src, o.normal_neighbours);
      EstimateNormals<ColourPoint>(dst, o.normal_neighbours);
      Counted<pcl::IterativeClosestPointWithNormals<ColourPoint, ColourPoint>> icp;
      icp.setCorrespondenceEstimation(ce);
      T = Run(icp, src, dst, o, guess, &r, &fitness);
    }
  } else {
    const auto src = ToPclXyz(scan, o.downsample_mm), dst = ToPclXyz(design, o.downsample_mm);
    r.scan_points = src->size();
    r.design_points = dst->size();
    switch (o.flavour) {
      case IcpFlavour::kPointToPlane: {
        const auto s = WithNormals(src, o.normal_neighbours),
                   d = WithNormals(dst, o.normal_neighbours);
        Counted<pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal>> icp;
        T = Run(icp, s, d, o, guess, &r, &fitness);
        break;
      }
      case IcpFlavour::kGeneralized: {
        Counted<pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>> icp;
        icp.setCorrespondenceRandomness(o.normal_neighbours);
        T = Run(icp, src, dst, o, guess, &r, &fitness);
        break;
      }
      default: {
        Counted<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>> icp;
        T = Run(icp, src, dst, o, guess, &r, &fitness);
        break;
      }
    }
  }
  r.T_design_scan = Eigen::Isometry3d(Eigen::Matrix4d(T.cast<double>()));
  r.rmse_mm = std::sqrt(std::max(0., fitness));
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

Eigen::Isometry3d PoseFromXyzAngles(double x, double y, double z, double rx, double ry, double rz) {
  const double d = M_PI / 180.;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(rz * d, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(ry * d, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rx * d, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

Cloud Transformed(const Cloud& cloud, const Eigen::Isometry3d& T) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  Cloud out;
  out.reserve(cloud.size());
  for (const Eigen::Vector3f& p : cloud) out.push_back(R * p + t);
  return out;
}

Cloud CropBox(const Cloud& cloud, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi,
              Colours* colours) {
  const bool with_colours = colours && colours->size() == cloud.size();
  Cloud out;
  Colours kept;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud[i];
    if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
    out.push_back(p);
    if (with_colours) kept.push_back((*colours)[i]);
  }
  if (with_colours) *colours = std::move(kept);
  return out;
}

cv::Mat BoxMask(const cv::Mat& xyz, const Eigen::Isometry3d& T, const Eigen::Vector3f& lo,
                const Eigen::Vector3f& hi) {
  if (xyz.type() != CV_32FC3) throw Error("BoxMask: expected a CV_32FC3 XYZ image");
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  cv::Mat mask(xyz.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < xyz.rows; ++y) {
    for (int x = 0; x < xyz.cols; ++x) {
      const cv::Vec3f p = xyz.at<cv::Vec3f>(y, x);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
      const Eigen::Vector3f q = R * Eigen::Vector3f(p[0], p[1], p[2]) + t;
      if ((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all()) {
        mask.at<std::uint8_t>(y, x) = 255;
      }
    }
  }
  return mask;
}

Cloud DepthEdges(const cv::Mat& xyz, double threshold) {
  if (xyz.type() != CV_32FC3) throw Error("DepthEdges: expected a CV_32FC3 XYZ image");
  Cloud out;
  for (int y = 0; y < xyz.rows; ++y) {
    for (int x = 0; x < xyz.cols; ++x) {
      const cv::Vec3f p = xyz.at<cv::Vec3f>(y, x);
      if (!std::isfinite(p[2])) continue;
      bool edge = false;
      for (int dy = -1; dy <= 1 && !edge; ++dy) {
        for (int dx = -1; dx <= 1 && !edge; ++dx) {
          const int u = x + dx, v = y + dy;
          if ((dx == 0 && dy == 0) || u < 0 || v < 0 || u >= xyz.cols || v >= xyz.rows) continue;
          const float z = xyz.at<cv::Vec3f>(v, u)[2];
          edge = std::isfinite(z) && std::abs(z - p[2]) > threshold;
        }
      }
      if (edge) out.emplace_back(p[0], p[1], p[2]);
    }
  }
  return out;
}

RegionEvaluation EvaluateRegions(const Cloud& scan, const Cloud& design, int n) {
  RegionEvaluation ev;
  if (design.empty() || n <= 0) return ev;
  Eigen::Vector3f lo = design.front(), hi = design.front();
  for (const Eigen::Vector3f& p : design) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3f size = (hi - lo).cwiseMax(Eigen::Vector3f::Constant(1e-3f));
  auto cell = [&](const Eigen::Vector3f& p, std::tuple<int, int, int>* key) {
    const Eigen::Vector3f u = (p - lo).cwiseQuotient(size) * static_cast<float>(n);
    int i[3];
    for (int k = 0; k < 3; ++k) {
      if (u[k] < 0.f || u[k] > static_cast<float>(n)) return false;
      i[k] = std::min(n - 1, static_cast<int>(u[k]));
    }
    *key = {i[0], i[1], i[2]};
    return true;
  };
  std::map<std::tuple<int, int, int>, std::pair<Eigen::Vector3d, int>> s, d;
  std::tuple<int, int, int> key;
  for (const Eigen::Vector3f& p : scan) {
    if (!cell(p, &key)) continue;
    auto& e = s[key];
    if (e.second == 0) e.first.setZero();
    e.first += p.cast<double>();
    ++e.second;
  }
  for (const Eigen::Vector3f& p : design) {
    if (!cell(p, &key)) continue;
    auto& e = d[key];
    if (e.second == 0) e.first.setZero();
    e.first += p.cast<double>();
    ++e.second;
  }
  std::set<std::tuple<int, int, int>> all;
  for (const auto& [k, v] : s) all.insert(k);
  for (const auto& [k, v] : d) all.insert(k);
  for (const auto& k : all) {
    const auto is = s.find(k), id = d.find(k);
    if (is == s.end() || id == d.end()) {
      ++ev.skipped;
      continue;
    }
    RegionError r;
    std::tie(r.ix, r.iy, r.iz) = k;
    r.scan_points = is->second.second;
    r.design_points = id->second.second;
    r.mean_scan = is->second.first / r.scan_points;
    r.mean_design = id->second.first / r.design_points;
    ev.mean_abs_error_mm += r.error().cwiseAbs();
    ev.mean_distance_mm += r.error().norm();
    ev.regions.push_back(r);
  }
  if (!ev.regions.empty()) {
    ev.mean_abs_error_mm /= static_cast<double>(ev.regions.size());
    ev.mean_distance_mm /= static_cast<double>(ev.regions.size());
  }
  return ev;
}

std::string RegionsCsv(const RegionEvaluation& ev) {
  std::string out =
      "ix,iy,iz,scan_points,design_points,scan_x,scan_y,scan_z,design_x,design_y,design_z,"
      "error_x,error_y,error_z\n";
  for (const RegionError& r : ev.regions) {
    const Eigen::Vector3d e = r.error();
    out += fmt::format(
        "{},{},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f}\n", r.ix,
        r.iy, r.iz, r.scan_points, r.design_points, r.mean_scan.x(), r.mean_scan.y(),
        r.mean_scan.z(), r.mean_design.x(), r.mean_design.y(), r.mean_design.z(), e.x(), e.y(),
        e.z());
  }
  return out;
}

}  // namespace tubescope
