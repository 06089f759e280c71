// The processed frames' meshes as the report and the viewer show them: every done frame with a
// stored mesh (results/meshes/NNNNNN.ply), loaded and re-expressed against the first done
// frame's cylinder (the deformation reference; or against the nominal diameter).
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "analysis/surface/specimen_frame.h"
#include "analysis/surface/surface_mesh.h"
#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope {

enum class DeviationReference { kFirstFrame, kNominal };

struct FrameMeshRef {
  int frame = 0;
  double timestamp_s = 0.;
  std::filesystem::path file;  // the PLY
  SpecimenFrame specimen;      // the frame's own specimen frame (from its corrected cylinder)
};

class FrameMeshes {
 public:
  FrameMeshes(const TestRecord& record, Database& db,
              DeviationReference reference = DeviationReference::kFirstFrame);
  const std::vector<FrameMeshRef>& frames() const { return frames_; }
  bool empty() const { return frames_.empty(); }
  // Index into frames() of `frame`, or nullopt.
  std::optional<std::size_t> Find(int frame) const;
  // The mesh of frames()[i] in the reference frame, deviation from the reference cylinder
  // (kFirstFrame: the first frame's fitted radius; kNominal: half the nominal diameter).
  // Throws InputError naming the file when the PLY cannot be read.
  TriangleMesh Load(std::size_t i) const;

 private:
  std::vector<FrameMeshRef> frames_;
  SpecimenFrame reference_;
  double reference_radius_mm_ = 0.;
};

}  // namespace tubescope
