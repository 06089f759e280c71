// Meshes for other tools: VTK XML PolyData (.vtp, binary, zlib-compressed) with the radial
// deviation as the point scalar "deviation_mm", which ParaView colours by directly. The PLY
// that `process` writes carries the same data (property `deviation`).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "analysis/surface/surface_mesh.h"

namespace tubescope {

// A ParaView time collection: `datasets` (timestamp s, file name beside the .pvd) written to
// `file` atomically.
void SavePvd(const std::filesystem::path& file,
             const std::vector<std::pair<double, std::string>>& datasets);

// Written atomically. Throws Error naming the file on failure.
void SaveVtp(const TriangleMesh& mesh, const std::filesystem::path& file);
// Reads a .vtp with triangles (and "deviation_mm" if present). Throws InputError naming the file.
TriangleMesh LoadVtp(const std::filesystem::path& file);

}  // namespace tubescope
