// Fit weights from each point's matching sigma (PipelineOptions::fit_weights):
// median sigma / sigma, so that a typical point weighs 1 and a robust loss's threshold keeps
// its meaning in mm. Used by the stagger, cylinder and section circle fits.
#pragma once

#include <algorithm>
#include <span>
#include <vector>

namespace tubescope {

// Median of the positive sigmas; 0 when there is none.
inline double MedianSigma(std::span<const float> given) {
  std::vector<float> sigma(given.begin(), given.end());
  std::erase_if(sigma, [](float v) { return !(v > 0.f); });
  if (sigma.empty()) return 0.;
  std::nth_element(sigma.begin(), sigma.begin() + sigma.size() / 2, sigma.end());
  return sigma[sigma.size() / 2];
}

// median / sigma per point (1 where a sigma is not positive); empty when median is not.
inline std::vector<double> SigmaWeights(std::span<const float> sigma, double median) {
  if (!(median > 0.)) return {};
  std::vector<double> w(sigma.size());
  for (std::size_t i = 0; i < sigma.size(); ++i) w[i] = sigma[i] > 0.f ? median / sigma[i] : 1.;
  return w;
}

inline std::vector<double> SigmaWeights(std::span<const float> sigma) {
  return SigmaWeights(sigma, MedianSigma(sigma));
}

}  // namespace tubescope
