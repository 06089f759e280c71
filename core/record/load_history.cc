#include "core/record/load_history.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/core.h>

namespace tubescope {
namespace {

// The first sample at or after controller time t (samples.size() where none is).
std::size_t FirstAtOrAfter(const std::vector<LoadSample>& samples, double t) {
  return static_cast<std::size_t>(
      std::lower_bound(samples.begin(), samples.end(), t,
                       [](const LoadSample& p, double v) { return p.time_s < v; }) -
      samples.begin());
}

}  // namespace

std::optional<LoadAt> InterpolateLoad(const std::vector<LoadSample>& s, double t_camera_s,
                                      double offset_s) {
  const double t = t_camera_s - offset_s;
  if (s.empty() || t < s.front().time_s || t > s.back().time_s) return std::nullopt;
  // The samples a, b around t (both the first where t is the log's first and only time).
  const std::size_t k = FirstAtOrAfter(s, t);
  const LoadSample& b = s[std::min(std::max<std::size_t>(k, 1), s.size() - 1)];
  const LoadSample& a = s[std::max<std::size_t>(k, 1) - 1];
  const double w = b.time_s > a.time_s ? (t - a.time_s) / (b.time_s - a.time_s) : 0.;
  LoadAt out;
  out.displacement_mm = a.displacement_mm + w * (b.displacement_mm - a.displacement_mm);
  if (a.load_kN && b.load_kN) out.load_kN = *a.load_kN + w * (*b.load_kN - *a.load_kN);
  out.cycle = w < 0.5 ? a.cycle : b.cycle;
  return out;
}

namespace {

// Per sample, the cycle counted from the displacement (see FrameLoad), and the dead band.
std::vector<int> CountedCycles(const std::vector<LoadSample>& samples, double* band) {
  double most = 0.;
  for (const LoadSample& p : samples) most = std::max(most, std::abs(p.displacement_mm));
  *band = 0.02 * most;
  std::vector<int> cycles;
  int cycle = 1, sign = 0;
  for (const LoadSample& p : samples) {
    const int s = p.displacement_mm > *band ? 1 : p.displacement_mm < -*band ? -1 : sign;
    if (sign == -1 && s == 1) ++cycle;
    sign = s;
    cycles.push_back(cycle);
  }
  return cycles;
}

}  // namespace

std::vector<FrameLoad> JoinFrames(const std::vector<LoadSample>& samples, double offset_s,
                                  const std::vector<FrameTime>& frames, double height_mm) {
  double band = 0.;
  const std::vector<int> counted = CountedCycles(samples, &band);
  const bool logged = !samples.empty() && samples.front().cycle.has_value();
  std::vector<FrameLoad> out;
  for (const FrameTime& f : frames) {
    FrameLoad r;
    r.frame = f.frame;
    r.timestamp_s = f.timestamp_s;
    const auto at = InterpolateLoad(samples, f.timestamp_s, offset_s);
    if (at) {
      r.in_log = true;
      r.displacement_mm = at->displacement_mm;
      r.load_kN = at->load_kN;
      r.drift_ratio = height_mm > 0. ? at->displacement_mm / height_mm : 0.;
      const double t = f.timestamp_s - offset_s;
      const std::size_t i = std::min(FirstAtOrAfter(samples, t), samples.size() - 1);
      r.cycle = logged && at->cycle ? *at->cycle : counted[i];
      r.half = r.displacement_mm > band ? "push" : r.displacement_mm < -band ? "pull" : "";
    }
    out.push_back(r);
  }
  // Peaks: the largest |displacement| of each (cycle, half) among the frames.
  std::map<std::pair<int, std::string>, std::size_t> best;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!out[i].in_log || out[i].half.empty()) continue;
    const auto key = std::pair{out[i].cycle, out[i].half};
    const auto it = best.find(key);
    if (it == best.end() ||
        std::abs(out[i].displacement_mm) > std::abs(out[it->second].displacement_mm)) {
      best[key] = i;
    }
  }
  for (const auto& [key, i] : best) out[i].peak = true;
  return out;
}

namespace {

// Pearson correlation of the frames' values with the displacement at offset `tau`; nullopt
// where fewer than `need` frames lie inside the log.
std::optional<double> CorrelationAt(const std::vector<LoadSample>& samples,
                                    const std::vector<FrameSignal>& frames, double tau,
                                    std::size_t need, int* used) {
  double sx = 0., sy = 0., sxx = 0., syy = 0., sxy = 0.;
  int n = 0;
  for (const FrameSignal& f : frames) {
    const auto at = InterpolateLoad(samples, f.timestamp_s, tau);
    if (!at) continue;
    const double x = at->displacement_mm, y = f.value;
    sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
    ++n;
  }
  if (used) *used = n;
  if (static_cast<std::size_t>(n) < need) return std::nullopt;
  const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
  if (vx <= 1e-12 || vy <= 1e-12) return std::nullopt;
  return (sxy - sx * sy / n) / std::sqrt(vx * vy);
}

}  // namespace

OffsetEstimate EstimateClockOffset(const std::vector<LoadSample>& samples,
                                   const std::vector<FrameSignal>& frames) {
  OffsetEstimate e;
  if (frames.size() < 3 || samples.size() < 2) {
    e.message = fmt::format("needs at least 3 measured frames and 2 log samples ({} and {})",
                            frames.size(), samples.size());
    return e;
  }
  const std::size_t need = std::max<std::size_t>(3, (frames.size() * 4 + 4) / 5);
  std::vector<double> dts;
  for (std::size_t i = 1; i < samples.size(); ++i)
    dts.push_back(samples[i].time_s - samples[i - 1].time_s);
  std::nth_element(dts.begin(), dts.begin() + dts.size() / 2, dts.end());
  const double spacing = std::max(dts[dts.size() / 2], 1e-3);
  std::vector<double> gaps;
  for (std::size_t i = 1; i < frames.size(); ++i)
    gaps.push_back(std::abs(frames[i].timestamp_s - frames[i - 1].timestamp_s));
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  const double interval = gaps[gaps.size() / 2];
  double t0 = 1e300, t1 = -1e300;
  for (const FrameSignal& f : frames)
    t0 = std::min(t0, f.timestamp_s), t1 = std::max(t1, f.timestamp_s);
  const double lo = t0 - samples.back().time_s, hi = t1 - samples.front().time_s;
  const double step = std::max(spacing, (hi - lo) / 20000.);  // at most 20 000 offsets
  std::vector<std::pair<double, double>> scan;                // (tau, correlation)
  for (double tau = lo; tau <= hi; tau += step) {
    if (const auto r = CorrelationAt(samples, frames, tau, need, nullptr))
      scan.emplace_back(tau, *r);
  }
  if (scan.empty()) {
    e.message = "no clock offset puts at least 80 % of the measured frames inside the log";
    return e;
  }
  auto best = std::max_element(scan.begin(), scan.end(),
                               [](const auto& a, const auto& b) { return a.second < b.second; });
  e.offset_s = best->first;
  e.correlation = best->second;
  for (double tau = best->first - step; tau <= best->first + step; tau += step / 20.) {
    const auto r = CorrelationAt(samples, frames, tau, need, nullptr);
    if (r && *r > e.correlation) e.correlation = *r, e.offset_s = tau;
  }
  CorrelationAt(samples, frames, e.offset_s, need, &e.frames);
  // The contiguous run of scanned offsets around the best within 0.01 of its correlation.
  std::size_t a = static_cast<std::size_t>(best - scan.begin()), b = a;
  while (a > 0 && scan[a - 1].second >= e.correlation - 0.01) --a;
  while (b + 1 < scan.size() && scan[b + 1].second >= e.correlation - 0.01) ++b;
  e.low_s = std::min(e.offset_s, scan[a].first), e.high_s = std::max(e.offset_s, scan[b].first);
  for (const auto& [tau, r] : scan) {
    if (std::abs(tau - e.offset_s) >= interval && r > e.runner_up_correlation) {
      e.runner_up_correlation = r;
      e.runner_up_offset_s = tau;
    }
  }
  e.ok = true;
  return e;
}

}  // namespace tubescope
