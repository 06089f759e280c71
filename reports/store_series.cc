#include "reports/store_series.h"

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/core.h>

namespace tubescope {

std::vector<ChartSeries> DiameterSeries(Database& db, const std::vector<LaserReading>& laser,
                                        double h) {
  std::map<int, double> time;
  for (const FrameRow& f : RunStore(db).Frames()) {
    if (f.status == FrameStatus::kDone) time[f.frame] = f.timestamp_s;
  }
  // frame -> (method, estimator) -> value
  std::map<int, std::map<std::pair<Method, Estimator>, Measurement>> values;
  for (const Measurement& m : ResultStore(db).Measurements()) {
    if (std::abs(m.height_mm - h) <= 0.5 && time.count(m.frame)) {
      values[m.frame][{m.method, m.estimator}] = m;
    }
  }
  ChartSeries unc{"uncorrected", {}, {}, {}, ChartStyle::kLine},
      cor{"corrected", {}, {}, {}, ChartStyle::kLine},
      las{"laser", {}, {}, {}, ChartStyle::kMarkers};
  for (int i = 0; i < 3; ++i) {
    unc.rgb[i] = kUncorrectedRgb[i];
    cor.rgb[i] = kCorrectedRgb[i];
    las.rgb[i] = kLaserRgb[i];
  }
  // The corrected curve's +-2 sigma, where its diameters have one.
  ChartSeries band{"corrected +-2 sigma", {}, {}, {}, ChartStyle::kBand};
  for (int i = 0; i < 3; ++i) band.rgb[i] = kCorrectedRgb[i];
  auto pick = [](const std::map<std::pair<Method, Estimator>, Measurement>& v,
                 Method m) -> const Measurement* {
    for (Estimator e : {Estimator::kMesh, Estimator::kFit}) {
      const auto it = v.find({m, e});
      if (it != v.end()) return &it->second;
    }
    return nullptr;
  };
  for (const auto& [frame, v] : values) {
    if (const Measurement* m = pick(v, Method::kUncorrected)) {
      unc.x.push_back(time[frame]);
      unc.y.push_back(m->diameter_mm);
    }
    if (const Measurement* m = pick(v, Method::kCorrected)) {
      cor.x.push_back(time[frame]);
      cor.y.push_back(m->diameter_mm);
      if (m->sigma) {
        band.x.push_back(time[frame]);
        band.y.push_back(m->diameter_mm - 2. * m->sigma->Total());
        band.y_upper.push_back(m->diameter_mm + 2. * m->sigma->Total());
      }
    }
  }
  for (const LaserReading& r : laser) {
    if (std::abs(r.height_mm - h) <= 0.5) {
      las.x.push_back(r.timestamp_s);
      las.y.push_back(r.diameter_mm);
    }
  }
  if (band.x.empty()) return {unc, cor, las};
  return {unc, band, cor, las};
}

}  // namespace tubescope

namespace tubescope {

std::string ToString(Metric m) {
  switch (m) {
    case Metric::kMaxAbs:
      return "M (mm)";
    case Metric::kMae:
      return "MAE (mm)";
    case Metric::kMre:
      return "MRE (%)";
    case Metric::kRmse:
      return "RMSE (mm)";
  }
  return "?";
}

MetricChart MetricSeries(const std::vector<SectionMetrics>& rows, Metric metric) {
  std::map<double, int> category;  // height -> 1..N
  for (const SectionMetrics& m : rows) {
    if (!std::isnan(m.height_mm) && m.matched > 0) category[m.height_mm] = 0;
  }
  MetricChart out;
  for (auto& [h, k] : category) {
    k = static_cast<int>(out.categories.size()) + 1;
    out.categories.push_back(fmt::format("{:g} mm", h));
  }
  for (Method method : {Method::kUncorrected, Method::kCorrected}) {
    ChartSeries s;
    s.name = ToString(method);
    s.style = ChartStyle::kBars;
    const unsigned char* rgb = method == Method::kCorrected ? kCorrectedRgb : kUncorrectedRgb;
    std::copy(rgb, rgb + 3, s.rgb);
    bool has_mesh = false;
    for (const SectionMetrics& m : rows) {
      has_mesh |= m.method == method && m.estimator == Estimator::kMesh && m.matched > 0;
    }
    const Estimator wanted = has_mesh ? Estimator::kMesh : Estimator::kFit;
    std::map<double, double> by_height;
    for (const SectionMetrics& m : rows) {
      if (m.method != method || m.estimator != wanted || std::isnan(m.height_mm) ||
          m.matched == 0) {
        continue;
      }
      const double v = metric == Metric::kMaxAbs ? m.max_abs_mm
                       : metric == Metric::kMae  ? m.mae_mm
                       : metric == Metric::kMre  ? m.mre_percent
                                                 : m.rmse_mm;
      by_height[m.height_mm] = v;
    }
    for (const auto& [h, v] : by_height) {
      s.x.push_back(category[h]);
      s.y.push_back(v);
    }
    out.series.push_back(std::move(s));
  }
  return out;
}

std::vector<ChartSeries> TimingSeries(Database& db) {
  struct Group {
    const char* name;
    std::vector<std::string> prefixes;
    unsigned char rgb[3];
  };
  const std::vector<Group> groups = {{"total", {"frame_total"}, {20, 20, 20}},
                                     {"stereo + filters", {"stereo_and_filters"}, {30, 100, 220}},
                                     {"stagger", {"stagger"}, {230, 120, 20}},
                                     {"cylinders", {"cylinder_"}, {20, 160, 60}},
                                     {"meshing", {"mesh_"}, {180, 20, 40}}};
  std::vector<ChartSeries> out(groups.size());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    out[g].name = groups[g].name;
    std::copy(groups[g].rgb, groups[g].rgb + 3, out[g].rgb);
  }
  for (const FrameRow& f : RunStore(db).Frames()) {
    if (f.status != FrameStatus::kDone || !f.run_id) continue;
    const std::vector<StageTiming> timings = ResultStore(db).Timings(*f.run_id, f.frame);
    if (timings.empty()) continue;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      double sum = 0.;
      bool any = false;
      for (const StageTiming& t : timings) {
        for (const std::string& p : groups[g].prefixes) {
          if (t.stage.rfind(p, 0) == 0) {
            sum += t.seconds;
            any = true;
          }
        }
      }
      if (!any) continue;
      out[g].x.push_back(f.frame);
      out[g].y.push_back(sum);
    }
  }
  return out;
}

}  // namespace tubescope
