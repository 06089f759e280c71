#include "acquisition/sim/texture.h"

#include <algorithm>
#include <cmath>

namespace tubescope::sim {

namespace {
std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Coverage of a disc edge at signed distance `d` (negative inside) for footprint `w`.
double EdgeCoverage(double d, double w) { return std::clamp(0.5 - d / std::max(w, 1e-6), 0., 1.); }

// Dot layer shared by both textures: the largest coverage of the dots around (u, v) and the
// value of the covering dot. One hash per cell; jitter, radius and value come from its bits.
double DotCoverage(double u, double v, double cell, double rmin, double rmax, double fill,
                   std::uint64_t seed, double period_u, double w, double* value) {
  const long long nu = period_u > 0 ? std::max(1LL, std::llround(period_u / cell)) : 0;
  const double cu = nu ? period_u / static_cast<double>(nu) : cell;
  const long long iu = static_cast<long long>(std::floor(u / cu));
  const long long iv = static_cast<long long>(std::floor(v / cell));
  const double inv16 = 1. / 65536.;
  // A dot's centre lies at least 0.15 cell from its cell's edges, so a neighbour cell can only
  // reach this far into ours; skip neighbours on sides we are further than that from.
  const double fu = u / cu - static_cast<double>(iu), fv = v / cell - static_cast<double>(iv);
  const double reach_u = (rmax + w) / cu - 0.15, reach_v = (rmax + w) / cell - 0.15;
  const int du0 = fu < reach_u ? -1 : 0, du1 = 1. - fu < reach_u ? 1 : 0;
  const int dv0 = fv < reach_v ? -1 : 0, dv1 = 1. - fv < reach_v ? 1 : 0;
  double best = 0.;
  for (long long dv = dv0; dv <= dv1; ++dv) {
    for (long long du = du0; du <= du1; ++du) {
      const long long ku = iu + du;
      const long long kv = iv + dv;
      const long long key_u = nu ? ((ku % nu) + nu) % nu : ku;
      const std::uint64_t h =
          SplitMix(seed ^ (static_cast<std::uint64_t>(key_u) * 0x9E3779B97F4A7C15ull) ^
                   (static_cast<std::uint64_t>(kv) * 0xC2B2AE3D27D4EB4Full));
      if (static_cast<double>(h & 0xFFFF) * inv16 >= fill) continue;
      const double jx = static_cast<double>((h >> 16) & 0xFFFF) * inv16;
      const double jy = static_cast<double>((h >> 32) & 0xFFFF) * inv16;
      const double jr = static_cast<double>((h >> 48) & 0xFF) * (1. / 256.);
      const double px = (static_cast<double>(ku) + 0.15 + 0.7 * jx) * cu;
      const double py = (static_cast<double>(kv) + 0.15 + 0.7 * jy) * cell;
      const double r = rmin + (rmax - rmin) * jr;
      const double dx = u - px, dy = v - py;
      const double reach = r + w;
      if (dx * dx + dy * dy > reach * reach) continue;
      const double c = EdgeCoverage(std::sqrt(dx * dx + dy * dy) - r, w);
      if (c > best) {
        best = c;
        if (value) *value = static_cast<double>((h >> 56) & 0xFF) * (1. / 256.);
      }
    }
  }
  return best;
}
}  // namespace

std::uint64_t Hash(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  std::uint64_t h = SplitMix(a);
  h = SplitMix(h ^ b);
  h = SplitMix(h ^ c);
  return SplitMix(h ^ d);
}

double HashUniform(std::uint64_t h) {
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

double SpeckleTexture::Albedo(double u, double v, double w) const {
  // Coverage falls to the mean when the footprint is larger than the dots (band limit).
  const double c =
      DotCoverage(u, v, cell_mm, radius_min_mm, radius_max_mm, fill, seed, period_u_mm, w, nullptr);
  const double mean_cov = std::min(
      1., fill * M_PI * std::pow(0.5 * (radius_min_mm + radius_max_mm), 2) / (cell_mm * cell_mm));
  const double blend = std::clamp(w / (radius_min_mm * 2.) - 0.5, 0., 1.);
  const double cov = (1. - blend) * c + blend * mean_cov;
  return background + (dot - background) * cov;
}

double MottleTexture::Albedo(double u, double v, double w) const {
  double value = 0.5;
  const double c1 =
      DotCoverage(u, v, cell_mm, 0.2 * cell_mm, 0.45 * cell_mm, 0.7, seed, 0., w, &value);
  return std::clamp(base + contrast * c1 * (value - 0.5) * 2., 0.02, 0.95);
}

}  // namespace tubescope::sim
