#include "analysis/cloud/cloud_io.h"

#include "core/util/atomic_file.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "analysis/cloud/internal/cloud_file_check.h"
#include "core/util/error.h"

namespace tubescope {

CloudFile ReadCloudFile(const std::filesystem::path& file, double scale) {
  pcl::PCLPointCloud2 blob;
  const std::string ext = file.extension().string();
  int rc = -1;
  // PCL trusts the header: it is checked against the file first
  // (analysis/cloud/internal/cloud_file_check.h).
  if (ext == ".pcd") {
    internal::CheckPcdFile(file);
    rc = pcl::io::loadPCDFile(file.string(), blob);
  } else if (ext == ".ply") {
    internal::CheckPlyFile(file);
    rc = pcl::io::loadPLYFile(file.string(), blob);
  } else {
    throw InputError(file, "", "unknown point cloud format; expected .pcd or .ply");
  }
  if (rc < 0) throw InputError(file, "", "cannot be read as a point cloud");
  if (blob.data.size() < static_cast<std::size_t>(blob.width) * blob.height * blob.point_step) {
    throw InputError(file, "", "the point data is shorter than its header says");
  }
  bool has_rgb = false;
  for (const pcl::PCLPointField& f : blob.fields) has_rgb |= f.name == "rgb" || f.name == "rgba";
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  if (has_rgb) {
    pcl::fromPCLPointCloud2(blob, cloud);
  } else {
    pcl::PointCloud<pcl::PointXYZ> xyz;
    pcl::fromPCLPointCloud2(blob, xyz);
    pcl::copyPointCloud(xyz, cloud);
  }
  CloudFile out;
  out.width = static_cast<int>(cloud.width);
  out.height = static_cast<int>(cloud.height);
  const bool organized =
      cloud.height > 1 && cloud.size() == std::size_t(cloud.width) * cloud.height;
  if (organized) {
    out.xyz = cv::Mat(out.height, out.width, CV_32FC3,
                      cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()));
    if (has_rgb) out.bgr = cv::Mat(out.height, out.width, CV_8UC3, cv::Scalar::all(0));
  }
  const float s = static_cast<float>(scale);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    if (organized && has_rgb) {
      out.bgr.at<cv::Vec3b>(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width)) =
          cv::Vec3b(p.b, p.g, p.r);
    }
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    out.points.emplace_back(p.x * s, p.y * s, p.z * s);
    if (has_rgb) out.colours.emplace_back(p.r / 255.f, p.g / 255.f, p.b / 255.f);
    if (organized) {
      out.xyz.at<cv::Vec3f>(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width)) =
          cv::Vec3f(p.x * s, p.y * s, p.z * s);
    }
  }
  return out;
}

void WriteCloudFile(const std::filesystem::path& file, const CloudFile& c) {
  pcl::PointCloud<pcl::PointXYZRGB> out;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (!c.xyz.empty()) {
    out.width = static_cast<std::uint32_t>(c.xyz.cols);
    out.height = static_cast<std::uint32_t>(c.xyz.rows);
    out.is_dense = false;
    for (int y = 0; y < c.xyz.rows; ++y) {
      for (int x = 0; x < c.xyz.cols; ++x) {
        pcl::PointXYZRGB p;
        const cv::Vec3f q = c.xyz.at<cv::Vec3f>(y, x);
        p.x = std::isfinite(q[2]) ? q[0] : nan;
        p.y = std::isfinite(q[2]) ? q[1] : nan;
        p.z = std::isfinite(q[2]) ? q[2] : nan;
        if (!c.bgr.empty()) {
          const cv::Vec3b b = c.bgr.at<cv::Vec3b>(y, x);
          p.r = b[2];
          p.g = b[1];
          p.b = b[0];
        }
        out.push_back(p);
      }
    }
    out.width = static_cast<std::uint32_t>(c.xyz.cols);
    out.height = static_cast<std::uint32_t>(c.xyz.rows);
  } else {
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      pcl::PointXYZRGB p;
      p.getVector3fMap() = c.points[i];
      if (c.colours.size() == c.points.size()) {
        p.r = static_cast<std::uint8_t>(std::lround(std::clamp(c.colours[i].x(), 0.f, 1.f) * 255));
        p.g = static_cast<std::uint8_t>(std::lround(std::clamp(c.colours[i].y(), 0.f, 1.f) * 255));
        p.b = static_cast<std::uint8_t>(std::lround(std::clamp(c.colours[i].z(), 0.f, 1.f) * 255));
      }
      out.push_back(p);
    }
  }
  WriteAtomically(file, [&](const std::filesystem::path& tmp) {
    if (pcl::io::savePCDFileBinary(tmp.string(), out) < 0) {
      throw InputError(file, "", "cannot be written");
    }
  });
}

std::vector<Eigen::Vector3f> LoadCloud(const std::filesystem::path& file, double scale) {
  return ReadCloudFile(file, scale).points;
}

}  // namespace tubescope
