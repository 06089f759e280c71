// What a deformation view colours its mesh by: the radial deviation (the mesh's own), or a
// frame's field (hoop strain, axial strain, radial displacement) carried onto the mesh's
// vertices from the material points near each one. No VTK here.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "analysis/fields/frame_field.h"
#include "analysis/surface/surface_mesh.h"

namespace tubescope {

enum class MeshQuantity { kDeviation, kHoopStrain, kAxialStrain, kDisplacement };
std::string ToString(MeshQuantity q);  // "deviation", "hoop", "axial", "displacement"
// The quantity of a name ToString gives, or nullopt.
std::optional<MeshQuantity> ParseMeshQuantity(const std::string& name);
const std::vector<MeshQuantity>& MeshQuantities();
// A person's words for it ("radial deviation", "hoop strain", ...).
std::string Describe(MeshQuantity q);

struct MeshValues {
  MeshQuantity quantity = MeshQuantity::kDeviation;
  std::vector<float> values;  // per vertex; NaN: nothing measured there (drawn grey)
  std::string unit;           // the scalar bar's title: "mm" or "microstrain"
  std::string format;         // the bar's labels (printf)
  double range = 1.;          // the colour map spans [-range, range]
  int measured = 0;           // vertices with a value
};

// Per vertex of `mesh` (the reference frame's specimen frame, as FrameMeshes gives it):
// kDeviation the mesh's deviation_mm; otherwise the field's value (strain in microstrain,
// displacement in mm), a Gaussian-weighted mean of the followed points within `radius_mm` of
// the vertex (their positions in that frame), NaN where none is. `range` > 0 fixes the colour
// range, else the 99th percentile of |value| (at least 0.1 mm or 100 microstrain). Without a
// field every value is NaN.
MeshValues ValuesOnMesh(const TriangleMesh& mesh, MeshQuantity quantity, const FrameField* field,
                        double range = 0., double radius_mm = 10.);

}  // namespace tubescope
