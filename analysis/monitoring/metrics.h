// Stage 8: error metrics of measured diameters against a reference (reference/laser.csv, or
// the simulator's truth), as in paper 002 Fig. 21: M (largest absolute error), MAE, MRE (%)
// and RMSE per section height and method. A measurement is matched with the reference
// reading nearest in time at the same height (within the tolerances).
#pragma once

#include <optional>
#include <vector>

#include "core/record/measurement.h"
#include "core/record/test_record.h"
#include "core/util/options.h"

namespace tubescope {

struct MatchOptions {
  double time_tolerance_s = 1.0;
  double height_tolerance_mm = 1.0;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("time_tolerance_s", s.time_tolerance_s);
    v("height_tolerance_mm", s.height_tolerance_mm);
  }
  void Check() const;
};

// The reference diameter for a section height at a time, if a reading matches.
std::optional<double> ReferenceAt(const std::vector<LaserReading>& readings, double timestamp_s,
                                  double height_mm, const MatchOptions& options = {});

struct SectionMetrics {
  double height_mm = 0.;
  Method method = Method::kCorrected;
  Estimator estimator = Estimator::kMesh;
  int matched = 0;         // measurements with a reference reading
  int unmatched = 0;       // measurements without one
  double max_abs_mm = 0.;  // M
  double mae_mm = 0.;
  double mre_percent = 0.;
  double rmse_mm = 0.;
};

// One row per (height, method, estimator) present in `measurements`, sorted.
std::vector<SectionMetrics> CompareWithReference(const std::vector<Measurement>& measurements,
                                                 const std::vector<FrameTime>& frames,
                                                 const std::vector<LaserReading>& readings,
                                                 const MatchOptions& options = {});

// All sections pooled (height_mm = NaN) per method and estimator.
std::vector<SectionMetrics> PoolMetrics(const std::vector<Measurement>& measurements,
                                        const std::vector<FrameTime>& frames,
                                        const std::vector<LaserReading>& readings,
                                        const MatchOptions& options = {});

}  // namespace tubescope
