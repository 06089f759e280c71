// Internal to analysis (its DIC matchers' .cc files): the warp of a subset in rectified
// coordinates, shared by the rectified matcher (dic_refine.cc) and the raw-image one
// (dic_epipolar.cc, where it acts in each camera's locally rectified frame).
#pragma once

#include <cmath>

namespace tubescope::internal {

// The warp of a subset in a rectified pair, on the offsets (dx, dy) from its centre:
// dx' = a dx + b dy + c dx^2 / 2 + e dx dy + f dy^2 / 2 + u, dy' = dy + v. Rows stay rows (the
// vertical offset v, from calibration error, is one number over a subset); the horizontal part
// is affine (c = e = f = 0: these warps form a group, as inverse-compositional Gauss-Newton
// needs) or second order.
struct RowWarp {
  double a = 1., b = 0., u = 0., v = 0., c = 0., e = 0., f = 0.;
  // The horizontal position of the subset's pixel (dx, dy), relative to x.
  double X(int dx, int dy) const {
    return u + a * dx + b * dy + 0.5 * c * dx * dx + e * dx * dy + 0.5 * f * dy * dy;
  }
  // This warp after the inverse of the increment (du, da, db, dv[, dc, de, df]): W <- W o D^-1.
  // Exact for the affine warp; for the second-order one to first order in the increment (and
  // the product's third-order terms dropped), which leaves the fixed point, where the
  // increment is zero, unchanged.
  void ComposeInverse(const double* d, int n) {
    if (n == 4) {
      const double du = d[0], da = d[1], db = d[2], dv = d[3];
      const double ai = 1. / (1. + da), bi = -db * ai, ui = (db * dv - du) * ai;
      u += a * ui + b * -dv;
      b += a * bi;
      a *= ai;
      v -= dv;
      return;
    }
    const double du = d[0], da = d[1], db = d[2], dv = d[3], dc = d[4], de = d[5], df = d[6];
    const RowWarp w = *this;
    u = w.u - w.a * du - w.b * dv;
    a = w.a - w.a * da - w.c * du - w.e * dv;
    b = w.b - w.a * db - w.e * du - w.f * dv;
    c = w.c - w.a * dc - 2. * w.c * da;
    e = w.e - w.a * de - w.c * db - w.e * da;
    f = w.f - w.a * df - 2. * w.e * db;
    v = w.v - dv;
  }
  // A shape the row buffer covers and that neither folds nor grazes over the subset.
  bool Plausible(int r) const {
    return std::abs(a - 1.) <= 0.9 && std::abs(b) <= 1. && std::abs(c) * r <= 0.5 &&
           std::abs(e) * r <= 0.5 && std::abs(f) * r <= 0.5;
  }
};

}  // namespace tubescope::internal
