// Point cloud files (PCD, PLY) through PCL, kept behind plain Eigen vectors.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <vector>

namespace tubescope {

// Loads x, y, z of every finite point, multiplied by `scale` (e.g. 1000 for metres -> mm).
// Throws InputError naming the file if it cannot be read.
std::vector<Eigen::Vector3f> LoadCloud(const std::filesystem::path& file, double scale = 1.);

}  // namespace tubescope
