#include "analysis/monitoring/metrics.h"

#include <cmath>
#include <limits>
#include <map>
#include <tuple>

namespace tubescope {
namespace {

struct Accumulator {
  int matched = 0, unmatched = 0;
  double max_abs = 0., sum_abs = 0., sum_rel = 0., sum_sq = 0.;
  void Add(std::optional<double> ref, double value) {
    if (!ref) {
      ++unmatched;
      return;
    }
    const double e = value - *ref;
    ++matched;
    max_abs = std::max(max_abs, std::abs(e));
    sum_abs += std::abs(e);
    sum_rel += std::abs(e) / *ref;
    sum_sq += e * e;
  }
  SectionMetrics Finish(double h, Method m, Estimator est) const {
    SectionMetrics s;
    s.height_mm = h;
    s.method = m;
    s.estimator = est;
    s.matched = matched;
    s.unmatched = unmatched;
    if (matched > 0) {
      s.max_abs_mm = max_abs;
      s.mae_mm = sum_abs / matched;
      s.mre_percent = 100. * sum_rel / matched;
      s.rmse_mm = std::sqrt(sum_sq / matched);
    }
    return s;
  }
};

std::vector<SectionMetrics> Compare(const std::vector<Measurement>& measurements,
                                    const std::vector<FrameTime>& frames,
                                    const std::vector<LaserReading>& readings,
                                    const MatchOptions& o, bool pooled) {
  std::map<int, double> time;
  for (const FrameTime& f : frames) time[f.frame] = f.timestamp_s;
  std::map<std::tuple<double, int, int>, Accumulator> acc;
  for (const Measurement& m : measurements) {
    const auto it = time.find(m.frame);
    const std::optional<double> ref =
        it == time.end() ? std::nullopt : ReferenceAt(readings, it->second, m.height_mm, o);
    const double h = pooled ? 0. : m.height_mm;
    acc[{h, static_cast<int>(m.method), static_cast<int>(m.estimator)}].Add(ref, m.diameter_mm);
  }
  std::vector<SectionMetrics> out;
  for (const auto& [key, a] : acc) {
    const double h = pooled ? std::numeric_limits<double>::quiet_NaN() : std::get<0>(key);
    out.push_back(a.Finish(h, static_cast<Method>(std::get<1>(key)),
                           static_cast<Estimator>(std::get<2>(key))));
  }
  return out;
}

}  // namespace

void MatchOptions::Check() const {
  options::ExpectNonNegative("time_tolerance_s", time_tolerance_s);
  options::ExpectNonNegative("height_tolerance_mm", height_tolerance_mm);
}

std::optional<double> ReferenceAt(const std::vector<LaserReading>& readings, double t, double h,
                                  const MatchOptions& o) {
  const LaserReading* best = nullptr;
  for (const LaserReading& r : readings) {
    if (std::abs(r.height_mm - h) > o.height_tolerance_mm) continue;
    if (std::abs(r.timestamp_s - t) > o.time_tolerance_s) continue;
    if (!best || std::abs(r.timestamp_s - t) < std::abs(best->timestamp_s - t)) best = &r;
  }
  if (!best) return std::nullopt;
  return best->diameter_mm;
}

std::vector<SectionMetrics> CompareWithReference(const std::vector<Measurement>& measurements,
                                                 const std::vector<FrameTime>& frames,
                                                 const std::vector<LaserReading>& readings,
                                                 const MatchOptions& o) {
  return Compare(measurements, frames, readings, o, false);
}

std::vector<SectionMetrics> PoolMetrics(const std::vector<Measurement>& measurements,
                                        const std::vector<FrameTime>& frames,
                                        const std::vector<LaserReading>& readings,
                                        const MatchOptions& o) {
  return Compare(measurements, frames, readings, o, true);
}

}  // namespace tubescope
