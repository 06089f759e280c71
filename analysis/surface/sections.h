// Stage 7: diameters at the section heights, in the specimen frame (X = laser axis, Y = axis,
// heights = Y). Two estimators:
//  * mesh: the width of the Poisson mesh's cross-section along the laser line (the line
//    X through the axis at that height), outermost crossing on each side, i.e. what two
//    opposed laser rangefinders report. This is `diameter_mm` in the export.
//  * fit: 2 x the radius of a robust circle fitted to the points in a thin slab around the
//    height. Equal to the width for round sections; smaller/larger under ovalization.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "analysis/fit/circle_fit.h"
#include "analysis/surface/surface_mesh.h"
#include "core/record/measurement.h"

namespace tubescope {

struct SectionOptions {
  double slab_mm = 4.;  // thickness of the slab of points for the circle fit
  CircleFitOptions circle;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("slab_mm", s.slab_mm);
    v("circle", s.circle);
  }
  void Check() const;
};

struct Section {
  double height_mm = 0.;
  std::optional<double> mesh_width_mm;
  std::optional<double> fit_diameter_mm;
  double fit_rms_mm = 0.;
  std::size_t slab_points = 0;
  double fit_radius_factor = 0.;  // CircleFit::radius_variance_factor of the fit
  // Each estimate's sigma (set by the pipeline where the calibration has covariances).
  std::optional<SigmaBudget> mesh_sigma, fit_sigma;
  std::string note;  // why an estimator gave no value
  // Why the mesh width's sigma rests on weak geometry (its laser-line crossings seen by too few
  // points); empty: sound. Set with mesh_sigma.
  std::string mesh_flag;
  // The frame the section was measured in, from the specimen frame: a plane perpendicular to
  // the specimen's axis at rest (MakeSectionFrame, moved so that the fitted axis's point at
  // the height lies on its Y); empty: the specimen frame itself.
  std::optional<Eigen::Isometry3f> from_specimen;
};

// Width of the mesh along X at Y = height (both in the mesh's frame, the specimen frame);
// nullopt when the mesh does not reach the laser line on both sides.
std::optional<double> MeshWidthAlongX(const TriangleMesh& mesh, double height_mm);

// The mesh's outermost crossings of that line: x on the +X side and on the -X side (mm);
// nullopt when it does not reach the line on both sides.
std::optional<std::pair<double, double>> MeshCrossingsAlongX(const TriangleMesh& mesh,
                                                            double height_mm);

// The fit estimator at `height_mm`: `points` in the specimen frame. `sigma` (empty, or one per
// point): the circle fit weighs the slab's points by the slab's median sigma / sigma (the fit
// weights). A fit that fails leaves fit_diameter_mm empty and says why in `note`.
Section MeasureSection(const std::vector<Eigen::Vector3f>& points, double height_mm,
                       const SectionOptions& options = {}, std::span<const float> sigma = {});

// Both estimators: the fit as above and the width of `mesh` (specimen frame) along the laser
// line, which does not use the sigmas.
Section MeasureSection(const std::vector<Eigen::Vector3f>& points, const TriangleMesh& mesh,
                       double height_mm, const SectionOptions& options = {},
                       std::span<const float> sigma = {});

}  // namespace tubescope
