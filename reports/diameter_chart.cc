#include "reports/diameter_chart.h"

#include <cmath>
#include <map>

namespace tubescope {

std::vector<ChartSeries> DiameterSeries(const Store& store, const std::vector<LaserReading>& laser,
                                        double h) {
  std::map<int, double> time;
  for (const FrameRow& f : store.Frames()) {
    if (f.status == FrameStatus::kDone) time[f.frame] = f.timestamp_s;
  }
  // frame -> (method, estimator) -> value
  std::map<int, std::map<std::pair<Method, Estimator>, double>> values;
  for (const Measurement& m : store.Measurements()) {
    if (std::abs(m.height_mm - h) <= 0.5 && time.count(m.frame)) {
      values[m.frame][{m.method, m.estimator}] = m.diameter_mm;
    }
  }
  ChartSeries unc{"uncorrected", {}, {}, {}, false}, cor{"corrected", {}, {}, {}, false},
      las{"laser", {}, {}, {}, true};
  for (int i = 0; i < 3; ++i) {
    unc.rgb[i] = kUncorrectedRgb[i];
    cor.rgb[i] = kCorrectedRgb[i];
    las.rgb[i] = kLaserRgb[i];
  }
  auto pick = [](const std::map<std::pair<Method, Estimator>, double>& v, Method m, double* out) {
    for (Estimator e : {Estimator::kMesh, Estimator::kFit}) {
      const auto it = v.find({m, e});
      if (it != v.end()) {
        *out = it->second;
        return true;
      }
    }
    return false;
  };
  for (const auto& [frame, v] : values) {
    double d = 0.;
    if (pick(v, Method::kUncorrected, &d)) {
      unc.x.push_back(time[frame]);
      unc.y.push_back(d);
    }
    if (pick(v, Method::kCorrected, &d)) {
      cor.x.push_back(time[frame]);
      cor.y.push_back(d);
    }
  }
  for (const LaserReading& r : laser) {
    if (std::abs(r.height_mm - h) <= 0.5) {
      las.x.push_back(r.timestamp_s);
      las.y.push_back(r.diameter_mm);
    }
  }
  return {unc, cor, las};
}

}  // namespace tubescope
