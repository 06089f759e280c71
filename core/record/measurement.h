// What processing measures, as stored per frame (analysis/results/result_store.h): section
// diameters by method and estimator, the stagger shift of every moved pair, the fitted cylinders,
// the files written and the time each stage took.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tubescope {

// Without / with the stagger correction (paper 002 Fig. 20).
enum class Method { kUncorrected, kCorrected };
// Width of the mesh's section along the laser axis, or a robust circle fit of a slab.
enum class Estimator { kMesh, kFit };

std::string ToString(Method m);     // "uncorrected", "corrected"
std::string ToString(Estimator e);  // "mesh", "fit"
Method ParseMethod(const std::string& s);
Estimator ParseEstimator(const std::string& s);

// The parts of an estimate's standard deviation (mm), taken as independent
// (analysis/uncertainty/uncertainty.h says how each is found).
struct SigmaBudget {
  double calibration_mm = 0., matching_mm = 0., stagger_mm = 0., fit_mm = 0.;
  double Total() const;          // the root of the sum of squares
  std::string Dominant() const;  // "calibration", "matching", "stagger" or "fit"
};

struct Measurement {
  int frame = 0;
  double height_mm = 0.;
  double diameter_mm = 0.;
  Method method = Method::kCorrected;
  Estimator estimator = Estimator::kMesh;
  std::optional<double> fit_residual_mm;
  std::optional<SigmaBudget> sigma;  // none: not estimated (uncorrected, no covariance, old row)
  // Why the value or its sigma rests on weak geometry, one line; empty: sound (and rows
  // written before schema v12).
  std::string flag;
};

// A cloud or mesh written for a frame (path relative to results/).
struct Artifact {
  std::string kind;  // e.g. "cloud_A", "cloud_merged", "mesh"
  std::string path;
  std::int64_t point_count = 0;
  std::int64_t face_count = 0;
};

// The stagger correction of one pair in one frame: the translation (world x, z) that moves
// `pair`'s cloud onto `reference_pair`'s.
struct Stagger {
  std::string pair;            // '' in rows written before schema v5 (not recorded then)
  std::string reference_pair;  // '' likewise
  double px_mm = 0., pz_mm = 0.;
  std::optional<double> rms_mm;         // RMS of the slice residuals used (NULL before v5)
  std::optional<double> huber_cost_mm;  // sqrt(2 cost / residuals) of the robust fit
  int slices = 0;
  std::optional<double> sigma_px_mm, sigma_pz_mm;  // NULL before schema v8
};

// One method's estimate of a pair's shift (schema v10): every estimate made, the
// applied one (in `stagger`) among them.
struct StaggerEstimateRow {
  std::string pair;
  std::string method;  // "geometric" or "learned"
  double px_mm = 0., pz_mm = 0.;
  double seconds = 0.;
};

// The fitted cylinder of a frame (world frame): unit axis from base to top, the specimen
// frame's origin (axis point on the base plane), radius.
struct CylinderRow {
  Method method = Method::kCorrected;
  double axis[3] = {0., 1., 0.};
  double origin[3] = {0., 0., 0.};
  double radius_mm = 0.;
  double rms_mm = 0.;
  std::int64_t points = 0;
  std::optional<double> radius_sigma_mm;  // NULL before schema v8
};

struct StageTiming {
  std::string stage;
  double seconds = 0.;
};

// Everything a processed frame produces, committed atomically.
struct FrameRows {
  int frame = 0;
  std::int64_t run_id = 0;
  std::optional<std::int64_t> calibration_id;  // the calibrations row of the yaml used
  std::vector<Measurement> measurements;
  std::vector<Artifact> artifacts;
  std::vector<Stagger> stagger;  // one per pair moved onto the reference pair
  std::vector<StaggerEstimateRow> stagger_estimates;
  std::vector<StageTiming> timings;
  std::vector<CylinderRow> cylinders;
};

}  // namespace tubescope
