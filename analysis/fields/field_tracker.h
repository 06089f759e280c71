// Material points of the whole rig through a test (docs/tracking.md): on each pair's left camera
// a grid over the tube (where the reference frame's fitted cylinder faces both cameras, inside
// the specimen's box), followed by IC-GN in the left and right images against the reference
// frame's subsets, triangulated, moved by the frame's stagger correction (pairs other than the
// reference pair) and expressed in the specimen frame of the reference frame, which stays fixed
// in the lab while the column sways. Displacement and strain are then measured over all pairs'
// points together, so a strain window spanning the pairs' overlap has no seam.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "analysis/fields/field_options.h"
#include "analysis/fields/frame_field.h"
#include "analysis/fields/stagger_hold.h"
#include "analysis/fit/cylinder_fit.h"
#include "analysis/surface/specimen_frame.h"
#include "analysis/tracking/stereo_tracks.h"
#include "calibration/calibration.h"
#include "core/record/measurement.h"
#include "core/record/rig.h"

namespace tubescope {

class CalibrationSampler;

// What the reference frame's processing measured: its corrected cylinder fit and specimen
// frame (world).
struct FieldReference {
  int frame = 0;
  CylinderFit cylinder;
  SpecimenFrame specimen;
};

// The reference of `frame` from its stored corrected cylinder (world) and the rig's base plane
// and lasers; Error when the lasers are along the axis (MakeSpecimenFrame).
FieldReference MakeFieldReference(int frame, const CylinderRow& corrected, const Rig& rig);

class FieldTracker {
 public:
  // Builds the grid and follows the points at the reference frame (`images` and `shifts` are
  // the reference frame's): reference_field() is its field (zero displacement and strain).
  // Throws Error naming the camera when an image or a camera's calibration is missing, or when
  // no pair has a point to follow.
  FieldTracker(const Calibration& calibration, const Rig& rig, const FieldReference& reference,
               const std::map<std::string, cv::Mat>& images, const PairShifts& shifts,
               const FieldOptions& options);
  ~FieldTracker();
  FieldTracker(const FieldTracker&) = delete;
  FieldTracker& operator=(const FieldTracker&) = delete;

  const FrameField& reference_field() const { return reference_field_; }
  // Frame `frame`: each point seeded by its last good place (the previous call, or Resume()).
  // A pair that loses more than options.update_lost_fraction of the points it followed in the
  // previous call moves its reference to that call's frame when that follows more points;
  // at a `zero_load` frame a pair whose reference moved returns to the first reference when
  // that follows as many points (docs/tracking.md).
  FrameField Next(int frame, const std::map<std::string, cv::Mat>& images, const PairShifts& shifts,
                  bool zero_load = false);
  // A frame's images by camera id (throws Error naming the frame when they cannot be read).
  using ImagesOf = std::function<std::map<std::string, cv::Mat>(int frame)>;
  // Continue from a stored frame's seeds and chains (ReadFieldFile of a field made with this
  // reference and these options): `images_of` gives the images of a moved reference's frame
  // and of `previous`'s frame (for a later update). Throws Error naming the frame when its
  // points are not this grid's or those images cannot be read.
  void Resume(const FrameField& previous, const ImagesOf& images_of);
  // From the next frame on, each displacement's sigma holds the calibration's part too: the
  // RMS change of the displacement over `samples` calibrations drawn from the calibration's
  // covariance (DisplacementCovariances; generator seeded seed + frame, so a resumed run gives
  // the same digits). The strain's sigma keeps the matching part alone (a calibration error
  // moves neighbouring points alike). 0 or a calibration without covariance: none (default).
  void DrawCalibrations(int samples, std::uint64_t seed);
  std::size_t size() const { return reference_field_.points.size(); }
  // The options in use: those given, the windows widened for the image scale
  // (FieldOptions::ForImageScale at px_per_mm()).
  const FieldOptions& options() const { return options_; }
  // The fewest pixels per mm on the tube among the pairs' left cameras (where the tube is
  // nearest each; 0 when unknown).
  double px_per_mm() const { return px_per_mm_; }

 private:
  struct PairTracks;
  FrameField Track(int frame, const std::map<std::string, cv::Mat>& images,
                   const PairShifts& shifts, bool reference, bool zero_load);
  StereoTrackFrame Follow(PairTracks& pair, int frame, const cv::Mat& left, const cv::Mat& right,
                          bool reference, bool zero_load);
  void ResumePair(PairTracks& pair, const FrameField& previous, const ImagesOf& images_of);
  void Measure(FrameField& field) const;
  void CalibrationPart(int frame, const std::vector<StereoTrackFrame>& frames);

  FieldOptions options_;
  FieldReference reference_;
  std::vector<std::unique_ptr<PairTracks>> pairs_;
  FrameField reference_field_;
  int reference_updates_ = 0, reanchors_ = 0;
  double px_per_mm_ = 0.;
  std::unique_ptr<CalibrationSampler> sampler_;
  int calibration_samples_ = 0;
  std::uint64_t calibration_seed_ = 0;
};

}  // namespace tubescope
