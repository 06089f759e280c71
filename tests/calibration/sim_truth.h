// Test helper: the simulator's truth.yaml, read with plain FileStorage (tests only).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <filesystem>
#include <map>
#include <string>

namespace tubescope::testing {

struct TrueCamera {
  cv::Mat K, dist;
  Eigen::Isometry3d T_world_cam;
};

struct Truth {
  std::map<std::string, TrueCamera> cameras;
  std::map<std::string, double> baseline_mm;
};

inline Truth ReadTruth(const std::filesystem::path& dir) {
  cv::FileStorage fs((dir / "truth.yaml").string(), cv::FileStorage::READ);
  Truth t;
  for (const auto& n : fs["cameras"]) {
    TrueCamera c;
    n["K"] >> c.K;
    n["dist"] >> c.dist;
    cv::Mat T;
    n["T_world_cam"] >> T;
    Eigen::Matrix4d m;
    cv::cv2eigen(T, m);
    c.T_world_cam.matrix() = m;
    t.cameras[static_cast<std::string>(n["id"])] = c;
  }
  for (const auto& n : fs["pairs"]) {
    t.baseline_mm[static_cast<std::string>(n["id"])] = static_cast<double>(n["baseline_mm"]);
  }
  return t;
}

}  // namespace tubescope::testing
