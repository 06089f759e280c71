// Checks of a point cloud file's header against the file itself, before PCL reads it (PCL's
// readers trust the header: a PCD whose header lies crashes them, a PLY claiming 2e9 vertices
// exhausts memory). Private to analysis/cloud/cloud_io.cc; the fuzz harnesses call them too.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace tubescope::internal {

// Largest cloud a file may hold (points), and largest header (bytes).
inline constexpr std::uint64_t kMaxCloudPoints = 100'000'000;
inline constexpr std::size_t kMaxCloudHeaderBytes = 1 << 16;

struct CloudHeader {
  std::uint64_t points = 0;  // PCD: WIDTH x HEIGHT; PLY: vertices
  std::uint64_t width = 0, height = 0;
  bool has_xyz = false;
};

// PCD: VERSION/FIELDS/SIZE/TYPE/COUNT/WIDTH/HEIGHT/VIEWPOINT/POINTS/DATA consistent (same
// number of entries per field line, sizes 1/2/4/8, types I/U/F, POINTS = WIDTH x HEIGHT),
// x, y and z present as floats, and the data the header promises present in the file
// (binary: points x point size bytes; binary_compressed: the two sizes and the compressed
// bytes; ascii: one line per point). Throws InputError naming the file and the line or key.
CloudHeader CheckPcdFile(const std::filesystem::path& file);

// PLY: "ply", a known format, elements with counts that the file's length (binary) or line
// count (ascii) can hold, properties of known types, a vertex element with x, y, z.
CloudHeader CheckPlyFile(const std::filesystem::path& file);

}  // namespace tubescope::internal
