// Procedural textures fixed to material coordinates, band-limited by the sample footprint
// (edges are blended over the footprint width so that supersampled images do not alias).
#pragma once

#include <cstdint>

namespace tubescope::sim {

// Random dots (DIC speckle): one dot per square cell of `cell_mm`, jittered, radius in
// [radius_min_mm, radius_max_mm], present with probability `fill`.
struct SpeckleTexture {
  double cell_mm = 4.0;
  double radius_min_mm = 1.0;
  double radius_max_mm = 2.0;
  double fill = 0.8;
  double background = 0.72;  // albedo of the paint
  double dot = 0.06;         // albedo of the dots
  std::uint64_t seed = 1;
  // Length of u after which the pattern repeats (circumference); 0 = no wrap.
  double period_u_mm = 0.;

  double Albedo(double u_mm, double v_mm, double footprint_mm) const;
};

// Low-contrast mottled texture for the backdrop, plate and floor: two scales of
// grey blobs on a base albedo.
struct MottleTexture {
  double base = 0.45;
  double contrast = 0.25;
  double cell_mm = 25.;
  std::uint64_t seed = 7;
  double Albedo(double u_mm, double v_mm, double footprint_mm) const;
};

// Stateless hashing for deterministic noise: same inputs, same value, on any thread.
std::uint64_t Hash(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0, std::uint64_t d = 0);
double HashUniform(std::uint64_t h);  // [0, 1)

}  // namespace tubescope::sim
