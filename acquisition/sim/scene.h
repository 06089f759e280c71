// The simulated laboratory scene, in world coordinates (mm): a deforming speckled CFST
// specimen on a foundation plate, a textured backdrop and floor, calibration targets and
// point lights. Ray casting returns the nearest surface with its albedo and normal.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <vector>

#include "acquisition/sim/texture.h"
#include "core/record/rig.h"

namespace tubescope::sim {

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d dir;  // unit
};

// Deformation of the specimen at one instant.
struct Deformation {
  double bulge_amplitude_mm = 0.;  // peak outward radial displacement
  double bulge_height_mm = 110.;   // height of the bulge centre above the base
  double bulge_sigma_mm = 35.;     // Gaussian width along the height
  double bulge_angle_rad = 1.92;   // angle of the strongest side (from the specimen X axis)
  double bulge_ring = 0.6;         // angular profile ring + (1 - ring) cos(theta - angle)
  double sway_top_mm = 0.;         // lateral displacement of the top, along specimen X
  double ovalization_mm = 0.;      // radial amplitude of the cos(2 theta) mode
  double ovalization_angle_rad = 0.;
  double bulge_ovality = 0.;  // the bulge's angular profile times 1 + e cos 2(theta - angle)
  // The paint within two bulge sigmas of the bulge's height flaking off (0..1): its speckle
  // blends towards an independent one (another seed) by this weight. Paint, not geometry: the
  // material points do not move for it.
  double flaking = 0.;
  // Axial strain of the axis (negative: shortening under the axial load) and the radius's
  // strain with it (Poisson); sections rotating with the deflected axis (Euler-Bernoulli
  // bending: the axial strain varies across the section) or translating only (shear).
  double axial_strain = 0., radial_strain = 0.;
  bool rotate_sections = false;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("bulge_amplitude_mm", s.bulge_amplitude_mm);
    v("bulge_height_mm", s.bulge_height_mm);
    v("bulge_sigma_mm", s.bulge_sigma_mm);
    v("bulge_angle_rad", s.bulge_angle_rad);
    v("bulge_ring", s.bulge_ring);
    v("sway_top_mm", s.sway_top_mm);
    v("ovalization_mm", s.ovalization_mm);
    v("ovalization_angle_rad", s.ovalization_angle_rad);
    v("bulge_ovality", s.bulge_ovality);
    v("flaking", s.flaking);
    v("axial_strain", s.axial_strain);
    v("radial_strain", s.radial_strain);
    v("rotate_sections", s.rotate_sections);
  }
};

// Specimen geometry: material point (theta, h) sits at
//   c(h) + r(theta, h) (cos theta n(h) + sin theta e_z),  c(h) = base + z a + s(z) e_x,
// z = h (1 + axial_strain) its section's place along a (the tilted axis, base to top),
// s(z) = sway_top (z/H)^2 (3 - z/H) / 2 the cantilever deflection, n(h) = e_x, or with
// rotate_sections e_x turned towards -a by the deflection's slope atan(s'(z)) (the section
// stays perpendicular to the deflected axis), and r = R (1 + radial_strain) + bulge +
// ovalization. The true width of the tube at a height Y along a is measured along e_x in the
// plane perpendicular to a (WidthAlongX).
struct Specimen {
  Eigen::Vector3d base_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d(0., -1., 0.);  // unit, base to top
  Eigen::Vector3d e_x = Eigen::Vector3d(1., 0., 0.);    // unit, perpendicular to axis
  double radius_mm = 101.5;
  double height_mm = 1200.;
  Deformation deformation;
  SpeckleTexture speckle;

  // Caches derived values (e_z, angle cosines); call after changing any field above.
  void Prepare();
  Eigen::Vector3d e_z() const { return cache_.e_z; }
  double Sway(double z) const;  // at the place z (mm) along the axis
  double SwaySlope(double z) const;  // ds/dz
  double SwayCurvature(double z) const;  // d2s/dz2
  Eigen::Vector3d AxisPoint(double h) const;  // the centre of material section h
  Eigen::Vector3d AxisPointAt(double z) const;  // the deflected axis at the place z along a
  // The section's in-plane direction of theta = 0 (e_x, turned with rotate_sections).
  Eigen::Vector3d SectionX(double h) const;
  // r(theta, h) from cos/sin of theta.
  double Radius(double cos_t, double sin_t, double h) const;
  double Radius(double theta, double h) const;
  Eigen::Vector3d SurfacePoint(double theta, double h) const;
  // rho - r at p (zero on the surface, positive outside); also the material coordinates.
  double Implicit(const Eigen::Vector3d& p, double* theta = nullptr, double* h = nullptr) const;
  // The tube's width along e_x in the plane perpendicular to a at the place Y along a.
  double WidthAlongX(double Y) const;
  double MaxRadialDeviation() const;  // a bound: |bulge| + |ovalization|
  // The largest r(theta, h) - R over the surface (0.5° x 1 mm grid, then refined), where it is:
  // the bulge amplitude about the local axis as local_bulge.h measures it (ovalization included).
  struct RadialPeak {
    double deviation_mm = 0., height_mm = 0., angle_rad = 0.;
  };
  RadialPeak PeakRadialDeviation() const;

  // Nearest intersection distance along the ray with the lateral surface, h in [0, H].
  std::optional<double> Intersect(const Ray& ray, double t_max) const;

 private:
  struct Cache {
    bool ready = false;
    Eigen::Vector3d e_z = Eigen::Vector3d::Zero();
    double bulge_c = 1., bulge_s = 0., oval_c = 1., oval_s = 0.;
  } cache_;
};

// Planar calibration target (chessboard or asymmetric circle grid) on a white board.
// Board frame: point (i, j) of the pattern at the OpenCV object coordinates (z = 0).
struct Target {
  Board board;
  Eigen::Isometry3d T_world_board = Eigen::Isometry3d::Identity();
  double margin_squares = 1.0;  // white border beyond the pattern, in squares

  std::vector<Eigen::Vector3d> ObjectPoints() const;  // OpenCV order, board frame
  void SetPose(const Eigen::Isometry3d& T_world_board_in) {
    T_world_board = T_world_board_in;
    T_board_world = T_world_board_in.inverse();
  }
  Eigen::Isometry3d T_board_world = Eigen::Isometry3d::Identity();  // kept with SetPose
  std::optional<double> Intersect(const Ray& ray, double* u, double* v) const;
  double Albedo(double u, double v, double footprint_mm) const;
  void Extent(double* u0, double* v0, double* u1, double* v1) const;
};

struct Light {
  Eigen::Vector3d position;
  double intensity = 1.0;  // irradiance at 1000 mm facing the light, in units of full scale
};

struct Environment {
  // Backdrop: vertical plane through `backdrop_point` with normal `backdrop_normal`.
  Eigen::Vector3d backdrop_point{0., 0., 700.};
  Eigen::Vector3d backdrop_normal{0., 0., -1.};
  MottleTexture backdrop{0.50, 0.30, 40., 11};
  // Foundation plate: a box below the base plane, half size in the base plane, thickness down.
  double plate_half_size_mm = 450.;
  double plate_thickness_mm = 200.;
  MottleTexture plate{0.40, 0.20, 12., 12};
  MottleTexture floor{0.30, 0.15, 60., 13};
};

struct Hit {
  double t = 0.;
  Eigen::Vector3d point, normal;
  double albedo = 0.;
  enum class Object { kNone, kSpecimen, kTarget, kBackdrop, kPlate, kFloor } object = Object::kNone;
};

struct Scene {
  std::optional<Specimen> specimen;
  std::optional<Target> target;
  Environment environment;
  // Base frame of the foundation: the plate's top is the plane through base_point with
  // normal `up`; the floor lies plate_thickness below it.
  Eigen::Vector3d base_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d up = Eigen::Vector3d(0., -1., 0.);
  std::vector<Light> lights;
  double ambient = 0.12;

  // Call once after changing base_point / up (caches the plate's frame).
  void Prepare();
  // `spread`: angular size of one sample (rad), for texture band-limiting.
  Hit Cast(const Ray& ray, double spread) const;
  Eigen::Vector3d plate_x = Eigen::Vector3d::UnitX(), plate_z = Eigen::Vector3d::UnitZ();
  // Radiance (fraction of full scale before exposure) of a hit lit by the lights.
  double Shade(const Hit& hit) const;
};

}  // namespace tubescope::sim
