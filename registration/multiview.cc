#include "registration/multiview.h"

#include <pcl/common/transforms.h>
#include <pcl/point_types.h>
#include <pcl/registration/elch.h>
#include <pcl/registration/lum.h>
#include <pcl/registration/transformation_estimation_svd.h>

#include <chrono>
#include <cmath>

#include <fmt/core.h>

#include "core/record/pose.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;

// A view's points moved into the global frame by its estimated pose.
PclCloud::Ptr Global(const Cloud& view, const Eigen::Isometry3d& pose) {
  auto out = pcl::make_shared<PclCloud>();
  out->reserve(view.size());
  for (const Eigen::Vector3f& p : Transformed(view, pose)) out->push_back({p.x(), p.y(), p.z()});
  return out;
}

pcl::CorrespondencesPtr ToCorrespondences(const ViewLink& link) {
  auto c = pcl::make_shared<pcl::Correspondences>();
  c->reserve(link.matches.size());
  for (const auto& [a, b] : link.matches) c->emplace_back(a, b, 0.f);
  return c;
}

void Check(const MultiView& in) {
  const int n = static_cast<int>(in.views.size());
  if (n < 2) throw Error("multi-view refinement needs at least 2 views");
  if (in.T_global_view.size() != in.views.size()) {
    throw Error(
        fmt::format("multi-view refinement: {} views but {} poses", n, in.T_global_view.size()));
  }
  for (const ViewLink& l : in.links) {
    if (l.from < 0 || l.to < 0 || l.from >= n || l.to >= n || l.from == l.to) {
      throw Error(fmt::format("link {} -> {}: views are 0..{}", l.from, l.to, n - 1));
    }
    for (const auto& [a, b] : l.matches) {
      if (a < 0 || b < 0 || a >= static_cast<int>(in.views[l.from].size()) ||
          b >= static_cast<int>(in.views[l.to].size())) {
        throw Error(fmt::format("link {} -> {}: match ({}, {}) outside the views' {} and {} points",
                                l.from, l.to, a, b, in.views[l.from].size(),
                                in.views[l.to].size()));
      }
    }
  }
}

// LUM on the views pre-moved into the global frame (poses zero there): PCL's linearization is
// taken about the current pose, and its corrections come back as getTransformation(). One
// linearize-and-solve step per round, the views moved again by the corrected poses before the
// next: every step is then taken about zero, where the linearization is best (PCL's own
// iterations, linearized about poses that grow, diverged from 60 degrees off).
std::vector<Eigen::Isometry3d> Lum(const MultiView& in, const LoopOptions& o) {
  std::vector<Eigen::Isometry3d> poses = in.T_global_view;
  for (int round = 0; round < o.max_iterations; ++round) {
    pcl::registration::LUM<pcl::PointXYZ> lum;
    for (std::size_t v = 0; v < in.views.size(); ++v)
      lum.addPointCloud(Global(in.views[v], poses[v]));
    for (const ViewLink& l : in.links) {
      if (l.matches.size() >= 3) lum.setCorrespondences(l.from, l.to, ToCorrespondences(l));
    }
    lum.setMaxIterations(1);
    lum.compute();
    double step = 0.;
    for (std::size_t v = 0; v < in.views.size(); ++v) {
      const Eigen::Isometry3d correction(
          Eigen::Matrix4d(lum.getTransformation(static_cast<int>(v)).matrix().cast<double>()));
      const PoseDelta d = PoseDifference(Eigen::Isometry3d::Identity(), correction);
      step += d.degrees + d.millimetres;
      poses[v] = correction * poses[v];
    }
    if (!std::isfinite(step)) break;
    if (step / static_cast<double>(in.views.size()) < o.convergence) break;
  }
  return poses;
}

// ELCH: the loop transform from the (last -> first) link's matches (SVD), then PCL spreads it
// over the chain 0 -> 1 -> ... -> last.
std::vector<Eigen::Isometry3d> Elch(const MultiView& in) {
  const int last = static_cast<int>(in.views.size()) - 1;
  const ViewLink* closing = nullptr;
  for (const ViewLink& l : in.links) {
    if ((l.from == last && l.to == 0) || (l.from == 0 && l.to == last)) closing = &l;
  }
  if (!closing || closing->matches.size() < 3) {
    throw Error(
        fmt::format("ELCH needs a link between the last view ({}) and view 0 with at "
                    "least 3 matches to close the loop",
                    last));
  }
  std::vector<PclCloud::Ptr> global;
  for (std::size_t v = 0; v < in.views.size(); ++v)
    global.push_back(Global(in.views[v], in.T_global_view[v]));
  // Points of the last view and their partners in view 0, both in the global frame.
  PclCloud end_pts, start_pts;
  for (const auto& [a, b] : closing->matches) {
    const int ia = closing->from == last ? a : b, ib = closing->from == last ? b : a;
    end_pts.push_back((*global[last])[ia]);
    start_pts.push_back((*global[0])[ib]);
  }
  pcl::registration::TransformationEstimationSVD<pcl::PointXYZ, pcl::PointXYZ> svd;
  Eigen::Matrix4f loop = Eigen::Matrix4f::Identity();
  svd.estimateRigidTransformation(end_pts, start_pts, loop);
  pcl::registration::ELCH<pcl::PointXYZ> elch;
  for (const auto& c : global) elch.addPointCloud(c);
  elch.setLoopStart(0);
  elch.setLoopEnd(last);
  elch.setLoopTransform(loop);
  elch.compute();
  const auto graph = elch.getLoopGraph();
  std::vector<Eigen::Isometry3d> out;
  for (std::size_t v = 0; v < in.views.size(); ++v) {
    out.push_back(
        Eigen::Isometry3d(Eigen::Matrix4d((*graph)[v].transform.matrix().cast<double>())) *
        in.T_global_view[v]);
  }
  // ELCH moves view 0 too (by its weight); keep view 0 where it was, as LUM does.
  const Eigen::Isometry3d fix = in.T_global_view[0] * out[0].inverse();
  for (Eigen::Isometry3d& p : out) p = fix * p;
  return out;
}

}  // namespace

std::string ToString(LoopMethod m) { return m == LoopMethod::kLum ? "lum" : "elch"; }

LoopMethod ParseLoopMethod(const std::string& s) {
  if (s == "lum") return LoopMethod::kLum;
  if (s == "elch") return LoopMethod::kElch;
  throw Error("unknown loop closure method '" + s + "' (lum, elch)");
}

double MatchRms(const MultiView& in, const std::vector<Eigen::Isometry3d>& poses) {
  double sum = 0.;
  std::size_t n = 0;
  for (const ViewLink& l : in.links) {
    const Eigen::Isometry3d& A = poses[l.from];
    const Eigen::Isometry3d& B = poses[l.to];
    for (const auto& [a, b] : l.matches) {
      const Eigen::Vector3d pa = A * in.views[l.from][a].cast<double>();
      const Eigen::Vector3d pb = B * in.views[l.to][b].cast<double>();
      sum += (pa - pb).squaredNorm();
      ++n;
    }
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : 0.;
}

void LoopOptions::Check() const {
  options::ExpectInRange("max_iterations", max_iterations, 1, 100000);
  options::ExpectPositive("convergence", convergence);
}

LoopResult RefineViews(const MultiView& in, const LoopOptions& o) {
  o.Check();
  Check(in);
  const auto t0 = std::chrono::steady_clock::now();
  LoopResult r;
  r.rms_before_mm = MatchRms(in, in.T_global_view);
  r.T_global_view = o.method == LoopMethod::kLum ? Lum(in, o) : Elch(in);
  r.rms_after_mm = MatchRms(in, r.T_global_view);
  if (!std::isfinite(r.rms_after_mm) || r.rms_after_mm > r.rms_before_mm) {
    // Never hand back a worse model than was given.
    r.diverged = true;
    r.T_global_view = in.T_global_view;
    r.rms_after_mm = r.rms_before_mm;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace tubescope
