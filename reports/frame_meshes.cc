#include "reports/frame_meshes.h"

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"

#include "reports/radial_map_render.h"

namespace tubescope {
namespace fs = std::filesystem;

FrameMeshes::FrameMeshes(const TestRecord& record, Database& db, DeviationReference reference) {
  const Rig& rig = record.rig();
  double first_radius = 0.;
  const ResultStore results(db);
  for (const FrameRow& f : RunStore(db).Frames()) {
    if (f.status != FrameStatus::kDone) continue;
    std::string mesh_path;
    for (const Artifact& a : results.Artifacts(f.frame)) {
      if (a.kind == "mesh") mesh_path = a.path;
    }
    if (mesh_path.empty()) continue;
    const fs::path file = record.results_dir() / mesh_path;
    std::error_code ec;
    if (!fs::exists(file, ec)) continue;
    for (const CylinderRow& c : results.Cylinders(f.frame)) {
      if (c.method != Method::kCorrected) continue;
      CylinderFit fit;
      fit.axis = Eigen::Vector3d(c.axis[0], c.axis[1], c.axis[2]);
      fit.point = Eigen::Vector3d(c.origin[0], c.origin[1], c.origin[2]);
      fit.radius_mm = c.radius_mm;
      if (frames_.empty()) first_radius = c.radius_mm;
      frames_.push_back(
          {f.frame, f.timestamp_s, file, MakeSpecimenFrame(fit, rig.specimen, rig.lasers)});
      break;
    }
  }
  if (!frames_.empty()) reference_ = frames_.front().specimen;
  reference_radius_mm_ = reference == DeviationReference::kNominal
                             ? rig.specimen.nominal_diameter_mm / 2.
                             : first_radius;
}

std::optional<std::size_t> FrameMeshes::Find(int frame) const {
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    if (frames_[i].frame == frame) return i;
  }
  return std::nullopt;
}

TriangleMesh FrameMeshes::Load(std::size_t i) const {
  const FrameMeshRef& f = frames_.at(i);
  return InReferenceFrame(LoadPly(f.file), f.specimen, reference_, reference_radius_mm_);
}

}  // namespace tubescope
