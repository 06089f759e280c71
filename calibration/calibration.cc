#include "calibration/calibration.h"

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <cmath>

#include "core/record/pose.h"
#include "core/util/error.h"
#include "core/util/yaml_check.h"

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

cv::Mat RotationCv(const Eigen::Isometry3d& T) {
  cv::Mat R;
  cv::eigen2cv(Eigen::Matrix3d(T.linear()), R);
  return R;
}

cv::Mat TranslationCv(const Eigen::Isometry3d& T) {
  cv::Mat t;
  cv::eigen2cv(Eigen::Vector3d(T.translation()), t);
  return t;
}

Eigen::Isometry3d IsometryFromCv(const cv::Mat& R, const cv::Mat& t) {
  Eigen::Matrix3d r;
  Eigen::Vector3d v;
  cv::Mat R64, t64;
  R.convertTo(R64, CV_64F);
  t.convertTo(t64, CV_64F);
  cv::cv2eigen(R64, r);
  cv::cv2eigen(t64.reshape(1, 3), v);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = r;
  T.translation() = v;
  return T;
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
       << "id" << p.id << "left" << p.left << "right" << p.right << "R"
       << RotationCv(p.T_right_left) << "T" << TranslationCv(p.T_right_left) << "rms_px" << p.rms_px
       << "baseline_mm" << p.baseline_mm << "R1" << p.R1 << "R2" << p.R2 << "P1" << p.P1 << "P2"
       << p.P2 << "Q" << p.Q;
    if (!p.covariance.empty()) {
      fs << "covariance" << p.covariance << "corner_sigma_px" << p.corner_sigma_px;
    }
    if (!p.world_covariance.empty()) fs << "world_covariance" << p.world_covariance;
    fs << "}";
  }
  fs << "]";
}

namespace {

// A numeric single-channel matrix of this shape with finite values, as CV_64F.
cv::Mat ReadMat(const cv::FileNode& n, const std::filesystem::path& file, const std::string& key,
                int rows, int cols) {
  cv::Mat m;
  if (n.empty()) throw InputError(file, key, "missing");
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
  // The declared shape first: OpenCV allocates rows x cols before reading the data.
  if (!n.isMap() || !n["rows"].isInt() || !n["cols"].isInt() || !n["data"].isSeq()) {
    throw InputError(file, key, "expected an OpenCV matrix (rows, cols, dt, data)");
  }
  const int declared_rows = static_cast<int>(n["rows"]),
            declared_cols = static_cast<int>(n["cols"]);
  if (declared_rows != rows || declared_cols != cols) {
    throw InputError(file, key,
                     "expected a " + shape + " matrix, found " + std::to_string(declared_rows) +
                         "x" + std::to_string(declared_cols));
  }
  if (n["data"].size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {
    throw InputError(file, key,
                     "expected " + std::to_string(rows * cols) + " values in data, found " +
                         std::to_string(n["data"].size()));
  }
  try {
    n >> m;
  } catch (const cv::Exception&) {
    throw InputError(file, key, "expected an OpenCV matrix");
  }
  if (m.empty() || m.channels() != 1) {
    throw InputError(file, key, "expected a " + shape + " matrix of numbers");
  }
  if (m.rows != rows || m.cols != cols) {
    throw InputError(file, key,
                     "expected a " + shape + " matrix, found " + std::to_string(m.rows) + "x" +
                         std::to_string(m.cols));
  }
  m.convertTo(m, CV_64F);
  if (!cv::checkRange(m)) throw InputError(file, key, "expected finite numbers (found NaN or inf)");
  return m;
}

double ReadNumber(const cv::FileNode& n, const std::filesystem::path& file,
                  const std::string& key) {
  if (n.empty()) return 0.;  // optional statistics
  if (!n.isReal() && !n.isInt()) throw InputError(file, key, "expected a number");
  const double v = static_cast<double>(n);
  if (!std::isfinite(v)) throw InputError(file, key, "expected a finite number");
  return v;
}

void CheckMat(const cv::Mat& m, const std::filesystem::path& file, const std::string& key, int rows,
              int cols) {
  if (m.rows != rows || m.cols != cols || m.type() != CV_64F) {
    throw InputError(
        file, key,
        "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " CV_64F matrix");
  }
  if (!cv::checkRange(m)) throw InputError(file, key, "expected finite numbers (found NaN or inf)");
}

void CheckRigid(const Eigen::Isometry3d& T, const std::filesystem::path& file,
                const std::string& key) {
  if (!IsRigid(T.matrix(), 1e-6)) {
    throw InputError(file, key, "expected a rigid motion (orthonormal rotation, det +1)");
  }
}

}  // namespace

void Calibration::Validate(const std::filesystem::path& file) const {
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const CameraCalibration& c = cameras[i];
    const std::string key = "cameras[" + std::to_string(i) + "]";
    if (c.id.empty()) throw InputError(file, key + ".id", "missing");
    if (c.image_size.width < 1 || c.image_size.height < 1 || c.image_size.width > kMaxImageSide ||
        c.image_size.height > kMaxImageSide) {
      throw InputError(file, key + ".image_size",
                       "expected [width, height] from 1 to " + std::to_string(kMaxImageSide) +
                           " px, found [" + std::to_string(c.image_size.width) + ", " +
                           std::to_string(c.image_size.height) + "]");
    }
    CheckMat(c.K, file, key + ".K", 3, 3);
    if (!(c.K.at<double>(0, 0) > 0.) || !(c.K.at<double>(1, 1) > 0.)) {
      throw InputError(file, key + ".K", "expected positive focal lengths fx, fy");
    }
    CheckMat(c.dist, file, key + ".dist", 1, 5);
    CheckRigid(c.T_world_cam, file, key + ".T_world_cam");
  }
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const PairCalibration& p = pairs[i];
    const std::string key = "pairs[" + std::to_string(i) + "]";
    for (const std::string* cam : {&p.left, &p.right}) {
      if (!Camera(*cam)) {
        throw InputError(file, key + (cam == &p.left ? ".left" : ".right"),
                         "pair " + p.id + " names camera '" + *cam +
                             "', which is not among the calibration's cameras");
      }
    }
    CheckRigid(p.T_right_left, file, key + ".R");
    if (!p.R1.empty()) {
      CheckMat(p.R1, file, key + ".R1", 3, 3);
      CheckMat(p.R2, file, key + ".R2", 3, 3);
      CheckMat(p.P1, file, key + ".P1", 3, 4);
      CheckMat(p.P2, file, key + ".P2", 3, 4);
      CheckMat(p.Q, file, key + ".Q", 4, 4);
    }
    const auto check_covariance = [&](const cv::Mat& c, const char* name, int n) {
      if (c.empty()) return;
      CheckMat(c, file, key + "." + name, n, n);
      for (int k = 0; k < n; ++k) {
        if (!(c.at<double>(k, k) >= 0.)) {
          throw InputError(file, key + "." + name,
                           "expected a covariance (a negative variance on the diagonal)");
        }
      }
    };
    check_covariance(p.covariance, "covariance", 24);
    check_covariance(p.world_covariance, "world_covariance", 30);
  }
}

namespace {
Calibration FromStorage(const cv::FileStorage& fs, const std::filesystem::path& file) {
  Calibration c;
  const cv::FileNode cams = fs["cameras"];
  if (!cams.isSeq()) throw InputError(file, "cameras", "expected a list");
  for (int i = 0; i < static_cast<int>(cams.size()); ++i) {
    const std::string key = "cameras[" + std::to_string(i) + "]";
    const cv::FileNode n = cams[i];
    if (!n.isMap()) throw InputError(file, key, "expected a map with id, image_size, K, ...");
    CameraCalibration cam;
    cam.id = static_cast<std::string>(n["id"]);
    if (cam.id.empty()) throw InputError(file, key + ".id", "missing");
    const cv::FileNode size = n["image_size"];
    if (!size.isSeq() || size.size() != 2 || !size[0].isInt() || !size[1].isInt()) {
      throw InputError(file, key + ".image_size", "expected [width, height] (integers)");
    }
    cam.image_size = cv::Size(static_cast<int>(size[0]), static_cast<int>(size[1]));
    cam.K = ReadMat(n["K"], file, key + ".K", 3, 3);
    cam.dist = ReadMat(n["dist"], file, key + ".dist", 1, 5);
    cam.rms_px = ReadNumber(n["rms_px"], file, key + ".rms_px");
    const cv::Mat T = ReadMat(n["T_world_cam"], file, key + ".T_world_cam", 4, 4);
    Eigen::Matrix4d m;
    cv::cv2eigen(T, m);
    if (!IsRigid(m, 1e-6)) {
      throw InputError(file, key + ".T_world_cam",
                       "expected a rigid motion (orthonormal rotation, det +1, last row 0 0 0 1)");
    }
    cam.T_world_cam.matrix() = m;
    c.cameras.push_back(cam);
  }
  const cv::FileNode pairs = fs["pairs"];
  if (!pairs.isSeq()) throw InputError(file, "pairs", "expected a list");
  for (int i = 0; i < static_cast<int>(pairs.size()); ++i) {
    const std::string key = "pairs[" + std::to_string(i) + "]";
    const cv::FileNode n = pairs[i];
    if (!n.isMap()) throw InputError(file, key, "expected a map with id, left, right, R, T, ...");
    PairCalibration p;
    p.id = static_cast<std::string>(n["id"]);
    p.left = static_cast<std::string>(n["left"]);
    p.right = static_cast<std::string>(n["right"]);
    if (p.id.empty() || p.left.empty() || p.right.empty()) {
      throw InputError(file, key, "expected id, left and right");
    }
    p.T_right_left = IsometryFromCv(ReadMat(n["R"], file, key + ".R", 3, 3),
                                    ReadMat(n["T"], file, key + ".T", 3, 1));
    p.rms_px = ReadNumber(n["rms_px"], file, key + ".rms_px");
    p.baseline_mm = ReadNumber(n["baseline_mm"], file, key + ".baseline_mm");
    if (!n["R1"].empty()) {
      p.R1 = ReadMat(n["R1"], file, key + ".R1", 3, 3);
      p.R2 = ReadMat(n["R2"], file, key + ".R2", 3, 3);
      p.P1 = ReadMat(n["P1"], file, key + ".P1", 3, 4);
      p.P2 = ReadMat(n["P2"], file, key + ".P2", 3, 4);
      p.Q = ReadMat(n["Q"], file, key + ".Q", 4, 4);
    }
    if (!n["covariance"].empty()) {
      p.covariance = ReadMat(n["covariance"], file, key + ".covariance", 24, 24);
      p.corner_sigma_px = ReadNumber(n["corner_sigma_px"], file, key + ".corner_sigma_px");
    }
    if (!n["world_covariance"].empty()) {
      p.world_covariance = ReadMat(n["world_covariance"], file, key + ".world_covariance", 30, 30);
    }
    c.pairs.push_back(p);
  }
  c.Validate(file);
  return c;
}

}  // namespace

Calibration Calibration::Load(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw InputError(file, "", "calibration not found; run 'tubescope calibrate' first");
  }
  const std::string text = ReadCheckedYaml(file);
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const std::exception& e) {
    throw InputError(file, "", std::string("not a readable calibration (") + e.what() + ")");
  }
  if (!fs.isOpened()) {
    throw InputError(file, "", "calibration not found; run 'tubescope calibrate' first");
  }
  if (!fs.root().isMap()) throw InputError(file, "", "expected a map with cameras and pairs");
  try {
    return FromStorage(fs, file);
  } catch (const cv::Exception& e) {
    // A node of an unexpected kind deeper down (OpenCV asserts instead of returning empty).
    throw InputError(file, "", "unexpected structure (" + e.err + ")");
  }
}

}  // namespace tubescope
