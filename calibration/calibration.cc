#include "calibration/calibration.h"

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"

namespace tubescope {

const CameraCalibration* Calibration::Camera(const std::string& id) const {
  for (const auto& c : cameras) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

CameraCalibration* Calibration::Camera(const std::string& id) {
  for (auto& c : cameras) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

const PairCalibration* Calibration::Pair(const std::string& id) const {
  for (const auto& p : pairs) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

void Calibration::Save(const std::filesystem::path& file) const {
  cv::FileStorage fs(file.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  if (!fs.isOpened()) throw Error(file.string() + ": cannot write calibration");
  fs << "units"
     << "mm";
  fs << "cameras"
     << "[";
  for (const CameraCalibration& c : cameras) {
    cv::Mat T;
    cv::eigen2cv(Eigen::Matrix4d(c.T_world_cam.matrix()), T);
    fs << "{"
       << "id" << c.id << "image_size"
       << "[:" << c.image_size.width << c.image_size.height << "]"
       << "K" << c.K << "dist" << c.dist << "rms_px" << c.rms_px << "T_world_cam" << T << "}";
  }
  fs << "]";
  fs << "pairs"
     << "[";
  for (const PairCalibration& p : pairs) {
    fs << "{"
       << "id" << p.id << "left" << p.left << "right" << p.right << "R" << p.R << "T" << p.T
       << "rms_px" << p.rms_px << "baseline_mm" << p.baseline_mm << "R1" << p.R1 << "R2" << p.R2
       << "P1" << p.P1 << "P2" << p.P2 << "Q" << p.Q << "}";
  }
  fs << "]";
}

namespace {
cv::Mat ReadMat(const cv::FileNode& n, const std::filesystem::path& file, const std::string& key,
                int rows, int cols) {
  cv::Mat m;
  if (n.empty()) throw InputError(file, key, "missing");
  try {
    n >> m;
  } catch (const cv::Exception&) {
    throw InputError(file, key, "expected an OpenCV matrix");
  }
  if (m.rows != rows || m.cols != cols) {
    throw InputError(file, key,
                     "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix");
  }
  m.convertTo(m, CV_64F);
  return m;
}
}  // namespace

Calibration Calibration::Load(const std::filesystem::path& file) {
  cv::FileStorage fs;
  try {
    fs.open(file.string(), cv::FileStorage::READ);
  } catch (const std::exception& e) {
    throw InputError(file, "", std::string("not a readable calibration (") + e.what() + ")");
  }
  if (!fs.isOpened()) {
    throw InputError(file, "", "calibration not found; run 'tubescope calibrate' first");
  }
  Calibration c;
  const cv::FileNode cams = fs["cameras"];
  if (!cams.isSeq()) throw InputError(file, "cameras", "expected a list");
  for (int i = 0; i < static_cast<int>(cams.size()); ++i) {
    const std::string key = "cameras[" + std::to_string(i) + "]";
    const cv::FileNode n = cams[i];
    CameraCalibration cam;
    cam.id = static_cast<std::string>(n["id"]);
    if (cam.id.empty()) throw InputError(file, key + ".id", "missing");
    const cv::FileNode size = n["image_size"];
    if (!size.isSeq() || size.size() != 2) {
      throw InputError(file, key + ".image_size", "expected [width, height]");
    }
    cam.image_size = cv::Size(static_cast<int>(size[0]), static_cast<int>(size[1]));
    cam.K = ReadMat(n["K"], file, key + ".K", 3, 3);
    cam.dist = ReadMat(n["dist"], file, key + ".dist", 1, 5);
    cam.rms_px = static_cast<double>(n["rms_px"]);
    const cv::Mat T = ReadMat(n["T_world_cam"], file, key + ".T_world_cam", 4, 4);
    Eigen::Matrix4d m;
    cv::cv2eigen(T, m);
    cam.T_world_cam.matrix() = m;
    c.cameras.push_back(cam);
  }
  const cv::FileNode pairs = fs["pairs"];
  if (!pairs.isSeq()) throw InputError(file, "pairs", "expected a list");
  for (int i = 0; i < static_cast<int>(pairs.size()); ++i) {
    const std::string key = "pairs[" + std::to_string(i) + "]";
    const cv::FileNode n = pairs[i];
    PairCalibration p;
    p.id = static_cast<std::string>(n["id"]);
    p.left = static_cast<std::string>(n["left"]);
    p.right = static_cast<std::string>(n["right"]);
    if (p.id.empty() || p.left.empty() || p.right.empty()) {
      throw InputError(file, key, "expected id, left and right");
    }
    p.R = ReadMat(n["R"], file, key + ".R", 3, 3);
    p.T = ReadMat(n["T"], file, key + ".T", 3, 1);
    p.rms_px = static_cast<double>(n["rms_px"]);
    p.baseline_mm = static_cast<double>(n["baseline_mm"]);
    if (!n["R1"].empty()) {
      p.R1 = ReadMat(n["R1"], file, key + ".R1", 3, 3);
      p.R2 = ReadMat(n["R2"], file, key + ".R2", 3, 3);
      p.P1 = ReadMat(n["P1"], file, key + ".P1", 3, 4);
      p.P2 = ReadMat(n["P2"], file, key + ".P2", 3, 4);
      p.Q = ReadMat(n["Q"], file, key + ".Q", 4, 4);
    }
    c.pairs.push_back(p);
  }
  return c;
}

}  // namespace tubescope
