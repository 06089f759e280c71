#include "analysis/fields/pair_bias.h"

#include <cmath>
#include <limits>

#include "analysis/fields/surface_fit.h"

namespace tubescope {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A followed point's distance from the reference axis now, with `shift` taken out (mm).
double RadiusNow(const FieldPoint& p, const Eigen::Vector3d& shift) {
  return std::hypot(p.x - shift.x(), p.z - shift.z());
}

// Whether q's reference place is within kPairBiasNeighbourMm of p's on the surface of radius R.
bool Neighbours(const FieldPoint& p, const FieldPoint& q, double R) {
  const double s = R * std::remainder(q.angle_deg - p.angle_deg, 360.) * M_PI / 180.;
  return std::hypot(s, q.y_ref - p.y_ref) <= kPairBiasNeighbourMm;
}

PairBiasRow Compare(const FrameField& f, int k, int j, const std::vector<Eigen::Vector3d>& shift,
                    double R) {
  PairBiasRow row;
  row.frame = f.frame;
  double sum_after = 0., sum_before = 0., ss = 0.;
  for (const FieldPoint& p : f.points) {
    if (p.pair != k || !p.followed()) continue;
    double after = 0., before = 0.;
    int n = 0;
    for (const FieldPoint& q : f.points) {
      if (q.pair != j || !q.followed() || !Neighbours(p, q, R)) continue;
      after += RadiusNow(q, Eigen::Vector3d::Zero());
      before += RadiusNow(q, shift[static_cast<std::size_t>(j)]);
      ++n;
    }
    if (n < 2) continue;
    const double a = RadiusNow(p, Eigen::Vector3d::Zero()) - after / n;
    sum_after += a;
    ss += a * a;
    sum_before += RadiusNow(p, shift[static_cast<std::size_t>(k)]) - before / n;
    ++row.points;
  }
  if (row.points == 0) {
    row.after_mm = row.before_mm = row.after_sd_mm = kNaN;
    return row;
  }
  row.after_mm = sum_after / row.points;
  row.before_mm = sum_before / row.points;
  row.after_sd_mm = std::sqrt(std::max(0., ss / row.points - row.after_mm * row.after_mm));
  return row;
}

}  // namespace

std::vector<Eigen::Vector3d> AppliedShiftsSpecimen(const FrameField& field,
                                                   const std::vector<std::string>& pair_ids,
                                                   const Eigen::Matrix3d& R_specimen_world,
                                                   const PairShifts& estimated) {
  const PairShifts applied = field.shifts ? ShiftsOf(*field.shifts) : estimated;
  std::vector<Eigen::Vector3d> out(pair_ids.size(), Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < pair_ids.size(); ++k) {
    if (const auto it = applied.find(pair_ids[k]); it != applied.end()) {
      out[k] = R_specimen_world * Eigen::Vector3d(it->second.x(), 0., it->second.y());
    }
  }
  return out;
}

std::vector<PairBiasRow> MeasurePairBias(const FrameField& field,
                                         const std::vector<std::string>& pair_ids,
                                         const std::vector<Eigen::Vector3d>& shift_specimen) {
  const double R = MedianRadius(field);
  std::vector<PairBiasRow> out;
  const int pairs = static_cast<int>(pair_ids.size());
  std::vector<Eigen::Vector3d> shift = shift_specimen;  // pairs not given: none
  shift.resize(pair_ids.size(), Eigen::Vector3d::Zero());
  for (int k = 1; k < pairs; ++k) {
    for (int j = 0; j < k; ++j) {
      PairBiasRow row = Compare(field, k, j, shift, R);
      if (row.points == 0) continue;
      row.pair = pair_ids[static_cast<std::size_t>(k)];
      row.other = pair_ids[static_cast<std::size_t>(j)];
      out.push_back(row);
    }
  }
  return out;
}

}  // namespace tubescope
