// Point cloud files (PCD, PLY) through PCL, kept behind plain Eigen vectors.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <vector>

namespace tubescope {

struct CloudFile {
  std::vector<Eigen::Vector3f> points;   // finite points only, scaled
  std::vector<Eigen::Vector3f> colours;  // r, g, b in 0..1 per point when the file has colour
  cv::Mat xyz;  // organized files (height > 1): CV_32FC3 width x height, NaN = no point
  cv::Mat bgr;  // organized files with colour: CV_8UC3 image of the points' colours
  int width = 0, height = 0;
};

// Reads a .pcd or .ply with its colours (rgb / rgba field) and, for an organized cloud, its
// XYZ image. Throws InputError naming the file if it cannot be read.
CloudFile ReadCloudFile(const std::filesystem::path& file, double scale = 1.);

// Writes a binary PCD: organized (from `xyz`, and `bgr` when present) when xyz is set,
// otherwise the points (with colours when there is one per point). Atomically.
void WriteCloudFile(const std::filesystem::path& file, const CloudFile& cloud);

// Loads x, y, z of every finite point, multiplied by `scale` (e.g. 1000 for metres -> mm).
// Throws InputError naming the file if it cannot be read.
std::vector<Eigen::Vector3f> LoadCloud(const std::filesystem::path& file, double scale = 1.);

}  // namespace tubescope
