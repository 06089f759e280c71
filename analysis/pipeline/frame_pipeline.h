// One frame, end to end (docs/analysis.md): every pair's images -> stereo cloud in the world
// frame (stages 1-3) -> filters (2) -> stagger correction of every other pair onto the
// reference pair (4) -> for the corrected and the uncorrected merged cloud: cylinder fit and
// specimen frame (5), surface mesh (height field or Poisson) with radial deviation (6),
// sections (7).
#pragma once

#include <map>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>

#include "analysis/cloud/cloud_filters.h"
#include "analysis/pipeline/frame_result.h"
#include "analysis/pipeline/pipeline_options.h"
#include "analysis/stereo/stereo_reconstruction.h"
#include "calibration/calibration.h"
#include "core/record/rig.h"

namespace tubescope {

// Stage 2's options for one pair's cloud: `base`, adapted to a DIC grid's spacing.
FilterOptions PairFilterOptions(const FilterOptions& base, const PairCloud& cloud);

// Calibration with its rectification maps, prepared once for many frames.
class PreparedCalibration {
 public:
  // `float_maps`: also the float rectification maps the raw-image DIC matcher needs (8 bytes a
  // pixel: ~15 MB a 2 MP camera, 40 MB at 5 MP); the rectified matcher and SGBM use the
  // fixed-point maps alone.
  PreparedCalibration(const Calibration& calibration, const Rig& rig, bool float_maps = false);
  const Calibration& calibration() const { return calibration_; }
  const RectifyMaps& maps(const std::string& pair) const { return maps_.at(pair); }

 private:
  Calibration calibration_;
  std::map<std::string, RectifyMaps> maps_;
};

// `images`: camera id -> image. Throws Error naming the pair/camera when the frame cannot be
// measured (missing image, too few points, a fit that did not converge). `rest_axis` (world):
// the sections are perpendicular to it (the specimen's axis at rest, MakeSectionFrame);
// without, to each method's fitted axis.
FrameResult ProcessFrame(const std::map<std::string, cv::Mat>& images,
                         const PreparedCalibration& calibration, const Rig& rig,
                         const PipelineOptions& options = {},
                         const std::optional<Eigen::Vector3d>& rest_axis = std::nullopt);

}  // namespace tubescope
