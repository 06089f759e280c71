#include "analysis/cloud_io.h"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cmath>

#include "core/error.h"

namespace tubescope {

std::vector<Eigen::Vector3f> LoadCloud(const std::filesystem::path& file, double scale) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  const std::string ext = file.extension().string();
  int rc = -1;
  if (ext == ".pcd") {
    rc = pcl::io::loadPCDFile(file.string(), cloud);
  } else if (ext == ".ply") {
    rc = pcl::io::loadPLYFile(file.string(), cloud);
  } else {
    throw InputError(file, "", "unknown point cloud format; expected .pcd or .ply");
  }
  if (rc < 0) throw InputError(file, "", "cannot be read as a point cloud");
  std::vector<Eigen::Vector3f> out;
  out.reserve(cloud.size());
  for (const auto& p : cloud) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      out.emplace_back(static_cast<float>(p.x * scale), static_cast<float>(p.y * scale),
                       static_cast<float>(p.z * scale));
    }
  }
  return out;
}

}  // namespace tubescope
