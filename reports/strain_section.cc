#include "reports/strain_section.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/core.h>

#include "analysis/results/field_store.h"
#include "analysis/surface/radial_map.h"
#include "core/util/html.h"
#include "reports/field_frames.h"
#include "reports/radial_map_render.h"

namespace tubescope {
namespace {

constexpr unsigned char kHoopRgb[3] = {200, 40, 40};
constexpr unsigned char kMedianRgb[3] = {30, 100, 220};

// A field's strain (member, in microstrain) binned by angle (4 deg) and height (10 mm).
RadialMap StrainMap(const FrameField& f, double FieldPoint::*member) {
  RadialMap map;
  map.angle_step_deg = 4.;
  map.height_step_mm = 10.;
  double lo = 1e9, hi = -1e9;
  for (const FieldPoint& p : f.points) {
    if (!p.has_strain()) continue;
    lo = std::min(lo, p.y_ref);
    hi = std::max(hi, p.y_ref);
  }
  if (hi < lo) return map;
  map.height0_mm = std::floor(lo / map.height_step_mm) * map.height_step_mm;
  map.cols = 90;
  map.rows = static_cast<int>(std::ceil((hi - map.height0_mm) / map.height_step_mm)) + 1;
  std::vector<double> sum(static_cast<std::size_t>(map.rows * map.cols), 0.);
  std::vector<int> n(sum.size(), 0);
  for (const FieldPoint& p : f.points) {
    if (!p.has_strain()) continue;
    const int r = static_cast<int>((p.y_ref - map.height0_mm) / map.height_step_mm);
    const int c = std::min(map.cols - 1, static_cast<int>(p.angle_deg / map.angle_step_deg));
    const auto k = static_cast<std::size_t>(r * map.cols + c);
    sum[k] += 1e6 * (p.*member);
    ++n[k];
  }
  map.deviation.assign(sum.size(), std::nanf(""));
  for (std::size_t k = 0; k < sum.size(); ++k) {
    if (n[k] > 0) map.deviation[k] = static_cast<float>(sum[k] / n[k]);
  }
  return map;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct History {
  std::vector<double> t, peak, median, at_bulge, load;  // microstrain; load kN (NaN: none)
  std::vector<int> frames;
};

// Per frame: the peak and median hoop strain and that of the last frame's peak point.
History HoopHistory(const FieldFrames& frames, const CycleTable& table, int* bulge_point) {
  const FrameField last = frames.Load(frames.frames().back());
  const FieldPoint* peak = last.PeakHoop();
  *bulge_point = peak ? peak->id : -1;
  std::map<int, double> load;
  for (const FrameRecordRow& r : table.frames) {
    if (r.load && r.load->in_log && r.load->load_kN) load[r.frame] = *r.load->load_kN;
  }
  History h;
  for (const FieldFrameRef& ref : frames.frames()) {
    const FrameField f = frames.Load(ref);
    std::vector<double> hoop;
    double at = std::nan("");
    for (const FieldPoint& p : f.points) {
      if (!p.has_strain()) continue;
      hoop.push_back(1e6 * p.e_hoop);
      if (p.id == *bulge_point) at = 1e6 * p.e_hoop;
    }
    if (hoop.empty()) continue;
    h.frames.push_back(f.frame);
    h.t.push_back(ref.timestamp_s);
    h.peak.push_back(*std::max_element(hoop.begin(), hoop.end()));
    h.median.push_back(Median(hoop));
    h.at_bulge.push_back(at);
    h.load.push_back(load.count(f.frame) ? load.at(f.frame) : std::nan(""));
  }
  return h;
}

std::string SummaryTable(const FieldFrames& frames, Database& db, const History& h) {
  const std::vector<FieldFrameRow> rows = FieldStore(db).Frames();
  const FieldFrameRow& last = rows.back();
  const auto peak = std::max_element(h.peak.begin(), h.peak.end());
  std::string out =
      "<table><tr><th>reference frame</th><th>frames with a field</th><th>material "
      "points</th><th>followed at the last frame</th><th>largest hoop strain</th><th>at the "
      "last frame</th></tr>\n";
  out += fmt::format(
      "<tr><td>{}</td><td>{}</td><td>{}</td><td>{} ({:.1f} %)</td><td>{:.0f} µε (frame "
      "{})</td><td>{:.0f} µε at {:.0f} mm, {:.0f}°</td></tr></table>\n",
      last.reference_frame, frames.frames().size(), last.points, last.followed,
      100. * last.followed / std::max(1, last.points), peak == h.peak.end() ? 0. : *peak,
      peak == h.peak.end() ? -1 : h.frames[static_cast<std::size_t>(peak - h.peak.begin())],
      1e6 * last.peak_e_hoop.value_or(0.), last.peak_height_mm.value_or(0.),
      last.peak_angle_deg.value_or(0.));
  return out;
}

std::string Charts(const History& h, int bulge_point, const ChartWriter& chart) {
  std::string out = chart("strain_hoop_time",
                          {SeriesOf("peak hoop strain", h.t, h.peak, kHoopRgb),
                           SeriesOf("median hoop strain", h.t, h.median, kMedianRgb),
                           SeriesOf(fmt::format("at the bulge (point {})", bulge_point), h.t,
                                    h.at_bulge, kCorrectedRgb, ChartStyle::kMarkers)},
                          {"hoop strain over time", "time (s)", "microstrain", 900, 420});
  if (std::any_of(h.load.begin(), h.load.end(), [](double v) { return std::isfinite(v); })) {
    out +=
        chart("strain_hoop_load",
              {SeriesOf("peak hoop strain", h.load, h.peak, kHoopRgb),
               SeriesOf("at the bulge", h.load, h.at_bulge, kCorrectedRgb)},
              {"hoop strain against the load (hysteresis)", "load (kN)", "microstrain", 900, 420});
  }
  return out;
}

// The range of a map's colour bar: the 98th percentile of |value|, at least 100 microstrain.
double MapRange(const RadialMap& m) {
  std::vector<double> v;
  for (float x : m.deviation) {
    if (std::isfinite(x)) v.push_back(std::abs(x));
  }
  if (v.empty()) return 100.;
  const auto k = static_cast<std::ptrdiff_t>(0.98 * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return std::max(100., v[static_cast<std::size_t>(k)]);
}

std::string Maps(const FieldFrames& frames, const std::vector<int>& wanted,
                 const ImageWriter& image) {
  std::vector<const FieldFrameRef*> chosen;
  for (const FieldFrameRef& f : frames.frames()) {
    if (std::find(wanted.begin(), wanted.end(), f.frame) != wanted.end()) chosen.push_back(&f);
  }
  if (chosen.empty()) {
    chosen.push_back(&frames.frames().front());
    if (frames.frames().size() > 1) chosen.push_back(&frames.frames().back());
  }
  std::string out;
  for (const FieldFrameRef* f : chosen) {
    const FrameField field = frames.Load(*f);
    for (const auto& [name, member] :
         {std::pair{"hoop", &FieldPoint::e_hoop}, std::pair{"axial", &FieldPoint::e_axial}}) {
      const RadialMap map = StrainMap(field, member);
      if (map.rows == 0) continue;
      const std::string caption =
          fmt::format("frame {}: {} strain (Green-Lagrange)", f->frame, name);
      out += image(fmt::format("strain_{}_{:06d}", name, f->frame),
                   RenderAngleHeightMap(map, MapRange(map), "microstrain", caption), caption);
    }
  }
  return out;
}

}  // namespace

std::string StrainSection(const TestRecord& record, Database& db, const CycleTable& table,
                          const std::vector<int>& frames, const ChartWriter& chart,
                          const ImageWriter& image) {
  if (FieldStore(db).Frames().empty()) return "";
  const FieldFrames fields(record, db);
  int bulge_point = -1;
  const History h = HoopHistory(fields, table, &bulge_point);
  std::string out = "<h2 id=strain>Displacement and strain</h2>\n";
  out +=
      "<p>Material points followed from the reference frame by image correlation in each "
      "camera, strain from a local fit of their displacement (docs/tracking.md). Hoop: "
      "along the circumference, axial: along the axis; Green-Lagrange, in microstrain.</p>\n";
  out += SummaryTable(fields, db, h);
  if (!h.t.empty()) out += Charts(h, bulge_point, chart);
  out += Maps(fields, frames, image);
  return out;
}

}  // namespace tubescope
