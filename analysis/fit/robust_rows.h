// A robust loss per residual inside one Ceres residual block of many residuals. Ceres applies
// a LossFunction to a whole block, so a point per block was the only way to a loss per point,
// and Ceres's bookkeeping per block then cost more than the model (the stagger and cylinder
// fits, 25,000 and 4,000 points). Here each residual r becomes r' = sign(r) sqrt(rho(r^2)), so
// the block's cost is the same sum of rho; its Jacobian row is scaled by dr'/dr.
#pragma once

#include <cmath>

namespace tubescope {

// Huber with scale `delta` (> 0; 0 = plain least squares): rho(s) = s for s <= delta^2, else
// 2 delta sqrt(s) - delta^2. Rewrites *r, returns dr'/dr.
inline double HuberRow(double delta, double* r) {
  if (delta <= 0. || std::abs(*r) <= delta) return 1.;
  *r = std::copysign(std::sqrt(2. * delta * std::abs(*r) - delta * delta), *r);
  return delta / std::abs(*r);
}

}  // namespace tubescope
