#include "analysis/uncertainty/uncertainty.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>

#include "calibration/calibration_covariance.h"
#include "core/record/board_layout.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

void CameraOf(const Eigen::VectorXd& p, int offset, cv::Mat* K, cv::Mat* D) {
  *K = (cv::Mat_<double>(3, 3) << p[offset], 0., p[offset + 2], 0., p[offset + 1], p[offset + 3],
        0., 0., 1.);
  *D = (cv::Mat_<double>(1, 5) << p[offset + 4], p[offset + 5], p[offset + 6], p[offset + 7],
        p[offset + 8]);
}

// X_right = R X_left + T from the parameters' angle-axis R and T.
Eigen::Isometry3d RightFromLeft(const Eigen::VectorXd& p) {
  return PoseFromAngleAxis(p.segment<6>(18));
}

std::vector<cv::Point2d> Normalized(const std::vector<Eigen::Vector2d>& px, const cv::Mat& K,
                                    const cv::Mat& D) {
  std::vector<cv::Point2d> in(px.size()), out;
  for (std::size_t i = 0; i < px.size(); ++i) in[i] = {px[i].x(), px[i].y()};
  if (in.empty()) return out;
  // Exact inversion (OpenCV's default stops after 5 iterations): the draws differ by
  // hundredths of a pixel.
  cv::undistortPoints(in, out, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-12));
  return out;
}

std::vector<Eigen::Vector2d> Project(const std::vector<Eigen::Vector3f>& world,
                                     const Eigen::Isometry3d& T_cam_world, const cv::Mat& K,
                                     const cv::Mat& D) {
  std::vector<cv::Point3d> in(world.size());
  for (std::size_t i = 0; i < world.size(); ++i) {
    const Eigen::Vector3d c = T_cam_world * world[i].cast<double>();
    in[i] = {c.x(), c.y(), c.z()};
  }
  std::vector<Eigen::Vector2d> px(world.size());
  if (in.empty()) return px;
  std::vector<cv::Point2d> out;
  const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
  cv::projectPoints(in, zero, zero, K, D, out);
  for (std::size_t i = 0; i < out.size(); ++i) px[i] = {out[i].x, out[i].y};
  return px;
}

}  // namespace

void UncertaintyOptions::Check() const {
  options::ExpectInRange("samples", samples, 0, 1000);
  options::ExpectInRange("draw_stride", draw_stride, 1, 100);
}

std::vector<Eigen::Vector3d> TriangulateWithParameters(
    const Eigen::VectorXd& p, const std::vector<Eigen::Vector2d>& left_px,
    const std::vector<Eigen::Vector2d>& right_px) {
  cv::Mat K1, D1, K2, D2;
  CameraOf(p, 0, &K1, &D1);
  CameraOf(p, 9, &K2, &D2);
  const std::vector<cv::Point2d> l = Normalized(left_px, K1, D1), r = Normalized(right_px, K2, D2);
  const Eigen::Isometry3d T = RightFromLeft(p);
  const Eigen::Matrix3d R = T.linear();
  // The right camera's centre and rays in the left frame.
  const Eigen::Vector3d c = -R.transpose() * T.translation();
  std::vector<Eigen::Vector3d> out(l.size());
  for (std::size_t i = 0; i < l.size(); ++i) {
    const Eigen::Vector3d u(l[i].x, l[i].y, 1.),
        v = R.transpose() * Eigen::Vector3d(r[i].x, r[i].y, 1.);
    // s u = c + t v in the least-squares sense: the midpoint of the closest points.
    const double uu = u.dot(u), uv = u.dot(v), vv = v.dot(v), uc = u.dot(c), vc = v.dot(c);
    const double det = uu * vv - uv * uv;
    const double s = (uc * vv - uv * vc) / det, t = (uv * uc - uu * vc) / det;
    out[i] = 0.5 * (s * u + c + t * v);
  }
  return out;
}

CalibrationSampler::CalibrationSampler(const Calibration& cal, const Rig& rig) {
  for (const StereoPair& sp : rig.pairs) {
    const PairCalibration* pc = cal.Pair(sp.id);
    if (!pc || pc->covariance.empty()) continue;
    const CameraCalibration* l = cal.Camera(pc->left);
    const CameraCalibration* r = cal.Camera(pc->right);
    if (!l || !r) continue;
    PairModel m;
    m.left = pc->left, m.right = pc->right;
    m.nominal = PairParameters(l->K, l->dist, r->K, r->dist, pc->T_right_left);
    Eigen::MatrixXd c;
    cv::cv2eigen(pc->world_covariance.empty() ? pc->covariance : pc->world_covariance, c);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (c + c.transpose()));
    m.root = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.).cwiseSqrt().asDiagonal();
    m.T_world_left = l->T_world_cam;
    // The world board's corners in front of both cameras and inside both images.
    const std::vector<Eigen::Vector3d> corners = BoardPoints(rig.world_board);
    std::vector<Eigen::Vector3f> board_f;
    for (const Eigen::Vector3d& corner : corners) board_f.push_back(corner.cast<float>());
    cv::Mat K1, D1, K2, D2;
    CameraOf(m.nominal, 0, &K1, &D1);
    CameraOf(m.nominal, 9, &K2, &D2);
    const Eigen::Isometry3d T_left_world = m.T_world_left.inverse();
    const auto lp = Project(board_f, T_left_world, K1, D1);
    const auto rp = Project(board_f, pc->T_right_left * T_left_world, K2, D2);
    const auto inside = [](const Eigen::Vector2d& q, cv::Size s) {
      return q.x() >= 0. && q.y() >= 0. && q.x() < s.width && q.y() < s.height;
    };
    for (std::size_t j = 0; j < corners.size(); ++j) {
      const double zl = (T_left_world * corners[j]).z();
      const double zr = (pc->T_right_left * T_left_world * corners[j]).z();
      if (zl <= 0. || zr <= 0. || !inside(lp[j], l->image_size) || !inside(rp[j], r->image_size))
        continue;
      m.board.push_back(corners[j]);
      m.board_left_px.push_back(lp[j]);
      m.board_right_px.push_back(rp[j]);
    }
    if (m.board.size() < 4) continue;  // no gauge: such a calibration could not have been made
    m.T_world_left_nominal = m.joint() ? m.T_world_left : WorldFromBoard(m, {m.nominal, {}});
    m.corner_sigma_px = pc->corner_sigma_px;
    models_[sp.id] = std::move(m);
    sampled_.push_back(sp.id);
  }
}

Eigen::Isometry3d CalibrationSampler::WorldFromBoard(const PairModel& m, const DrawnPair& d) {
  if (m.joint()) {
    // The board view's pose in the left camera, moved by the draw, is the world frame.
    return PoseFromAngleAxis(AngleAxisFromPose(m.T_world_left.inverse()) + d.gauge).inverse();
  }
  std::vector<Eigen::Vector2d> l = m.board_left_px, r = m.board_right_px;
  const Eigen::VectorXd& noise = d.board_noise_px;
  if (noise.size() == static_cast<Eigen::Index>(4 * l.size())) {
    for (std::size_t j = 0; j < l.size(); ++j) {
      l[j] += noise.segment<2>(2 * j);
      r[j] += noise.segment<2>(2 * (l.size() + j));
    }
  }
  const std::vector<Eigen::Vector3d> y = TriangulateWithParameters(d.parameters, l, r);
  Eigen::Matrix3Xd from(3, y.size()), to(3, y.size());
  for (std::size_t j = 0; j < y.size(); ++j) from.col(j) = y[j], to.col(j) = m.board[j];
  return Eigen::Isometry3d(Eigen::umeyama(from, to, false));
}

void CalibrationSampler::SetClouds(const PairClouds& clouds) {
  for (auto& [id, m] : models_) {
    const auto it = clouds.find(id);
    m.points = it == clouds.end() ? std::vector<Eigen::Vector3f>{} : it->second;
    cv::Mat K1, D1, K2, D2;
    CameraOf(m.nominal, 0, &K1, &D1);
    CameraOf(m.nominal, 9, &K2, &D2);
    const Eigen::Isometry3d T_left_world = m.T_world_left.inverse();
    const Eigen::Isometry3d T_right_left = RightFromLeft(m.nominal);
    m.left_px = Project(m.points, T_left_world, K1, D1);
    m.right_px = Project(m.points, T_right_left * T_left_world, K2, D2);
    const std::vector<Eigen::Vector3d> left =
        TriangulateWithParameters(m.nominal, m.left_px, m.right_px);
    m.nominal_world.resize(left.size());
    for (std::size_t i = 0; i < left.size(); ++i)
      m.nominal_world[i] = m.T_world_left_nominal * left[i];
  }
}

CalibrationSampler::Drawn CalibrationSampler::DrawCalibration(std::mt19937_64& rng) const {
  Drawn out;
  std::normal_distribution<double> normal;
  for (const auto& [id, m] : models_) {
    Eigen::VectorXd z(m.root.cols());
    for (int k = 0; k < z.size(); ++k) z[k] = normal(rng);
    const Eigen::VectorXd x = m.root * z;
    DrawnPair d{m.nominal + x.head(kPairParameters), {}};
    if (m.joint()) {
      d.gauge = x.tail<6>();
    } else if (m.corner_sigma_px > 0.) {
      d.board_noise_px.resize(static_cast<Eigen::Index>(4 * m.board.size()));
      for (int k = 0; k < d.board_noise_px.size(); ++k)
        d.board_noise_px[k] = m.corner_sigma_px * normal(rng);
    }
    out.pairs[id] = std::move(d);
  }
  return out;
}

Eigen::Isometry3d CalibrationSampler::WorldFromLeft(const std::string& pair,
                                                    const Drawn& drawn) const {
  const PairModel& m = models_.at(pair);
  const auto d = drawn.pairs.find(pair);
  if (d == drawn.pairs.end()) return m.T_world_left_nominal;
  return WorldFromBoard(m, d->second);
}

PairClouds CalibrationSampler::Apply(const Drawn& drawn) const {
  PairClouds out;
  for (const auto& [id, d] : drawn.pairs) out[id] = Moved(id, d);
  return out;
}

std::vector<Eigen::Vector3d> CalibrationSampler::Shifts(const std::string& pair,
                                                        const DrawnPair& drawn) const {
  const PairModel& m = models_.at(pair);
  const std::vector<Eigen::Vector3d> moved =
      TriangulateWithParameters(drawn.parameters, m.left_px, m.right_px);
  const Eigen::Isometry3d T = WorldFromBoard(m, drawn);
  std::vector<Eigen::Vector3d> out(m.points.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = T * moved[i] - m.nominal_world[i];
  return out;
}

std::vector<Eigen::Vector3f> CalibrationSampler::Moved(const std::string& pair,
                                                       const DrawnPair& drawn) const {
  const PairModel& m = models_.at(pair);
  const std::vector<Eigen::Vector3d> shifts = Shifts(pair, drawn);
  std::vector<Eigen::Vector3f> pts(m.points.size());
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = m.points[i] + shifts[i].cast<float>();
  return pts;
}

std::map<std::string, std::vector<Eigen::Matrix3d>> DisplacementCovariances(
    CalibrationSampler& sampler, const std::map<std::string, PlacePairs>& places, int samples,
    std::uint64_t seed) {
  std::map<std::string, std::vector<Eigen::Matrix3d>> out;
  PairClouds clouds;  // per pair the reference places, then the current ones
  for (const auto& [id, p] : places) {
    out[id].assign(p.reference.size(), Eigen::Matrix3d::Zero());
    std::vector<Eigen::Vector3f>& c = clouds[id];
    for (const Eigen::Vector3d& x : p.reference) c.push_back(x.cast<float>());
    for (const Eigen::Vector3d& x : p.current) c.push_back(x.cast<float>());
  }
  if (samples < 2 || sampler.pairs().empty()) return out;
  sampler.SetClouds(clouds);
  std::mt19937_64 rng(seed);
  for (int k = 0; k < samples; ++k) {
    const CalibrationSampler::Drawn drawn = sampler.DrawCalibration(rng);
    for (const auto& [id, d] : drawn.pairs) {
      const auto it = places.find(id);
      if (it == places.end()) continue;
      const std::vector<Eigen::Vector3d> shift = sampler.Shifts(id, d);
      const std::size_t n = it->second.reference.size();
      std::vector<Eigen::Matrix3d>& cov = out[id];
      for (std::size_t i = 0; i < n && n + i < shift.size(); ++i) {
        const Eigen::Vector3d e = shift[n + i] - shift[i];
        cov[i] += e * e.transpose() / static_cast<double>(samples);
      }
    }
  }
  return out;
}

std::optional<double> DrawRms(double nominal, const std::vector<std::optional<double>>& draws) {
  double sum2 = 0.;
  int n = 0;
  for (const std::optional<double>& d : draws) {
    if (!d) continue;
    sum2 += (*d - nominal) * (*d - nominal);
    ++n;
  }
  if (n < 2) return std::nullopt;
  return std::sqrt(sum2 / n);
}

}  // namespace tubescope
