#include "core/record/measurement.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace tubescope {

std::string ToString(Method m) { return m == Method::kCorrected ? "corrected" : "uncorrected"; }
std::string ToString(Estimator e) { return e == Estimator::kMesh ? "mesh" : "fit"; }
Method ParseMethod(const std::string& s) {
  return s == "corrected" ? Method::kCorrected : Method::kUncorrected;
}
Estimator ParseEstimator(const std::string& s) {
  return s == "fit" ? Estimator::kFit : Estimator::kMesh;
}

double SigmaBudget::Total() const {
  return std::sqrt(calibration_mm * calibration_mm + matching_mm * matching_mm +
                   stagger_mm * stagger_mm + fit_mm * fit_mm);
}

std::string SigmaBudget::Dominant() const {
  const std::pair<double, const char*> parts[] = {{calibration_mm, "calibration"},
                                                  {matching_mm, "matching"},
                                                  {stagger_mm, "stagger"},
                                                  {fit_mm, "fit"}};
  return std::max_element(std::begin(parts), std::end(parts),
                          [](const auto& a, const auto& b) { return a.first < b.first; })
      ->second;
}

}  // namespace tubescope
