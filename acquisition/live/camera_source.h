// A camera the acquisition loop can trigger and read. The GigE Vision implementation
// (Aravis) lives in aravis_camera.cc; arv.h stays out of every header.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/record/rig.h"
#include "core/util/error.h"

namespace tubescope {

// A camera fault: names the camera (rig id and/or serial) and, when a GenICam feature failed,
// the feature.
class CameraError : public Error {
 public:
  CameraError(const std::string& camera, const std::string& feature, const std::string& what);
  const std::string& camera() const { return camera_; }
  const std::string& feature() const { return feature_; }

 private:
  std::string camera_, feature_;
};

struct CameraInfo {
  std::string device_id;  // Aravis' id, e.g. "Aravis-Fake-SIM-0"
  std::string vendor, model, serial;
  std::string address;  // IP address (GigE Vision)
};

enum class GrabStatus { kOk, kTimeout, kIncomplete, kLost };
std::string ToString(GrabStatus s);

struct Grab {
  GrabStatus status = GrabStatus::kTimeout;
  cv::Mat image;                          // CV_8UC1 (Mono8) or CV_16UC1 (Mono16), owned
  std::uint64_t camera_timestamp_ns = 0;  // the camera's clock
  std::uint64_t host_timestamp_ns = 0;    // when the host had the whole buffer (CLOCK_REALTIME)
  std::string message;
};

// Transport counters since the camera was opened.
struct CameraCounters {
  std::uint64_t completed = 0, failures = 0, underruns = 0;
  std::uint64_t resent_packets = 0, missing_packets = 0;
  std::uint64_t bytes = 0;
  std::uint64_t late_buffers = 0;  // arrived after their shot was given up, dropped
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  virtual const CameraInfo& info() const = 0;
  // Applies the rig's acquisition settings and starts streaming, waiting for triggers.
  // Throws CameraError naming the camera and the feature that failed.
  virtual void Start(const Acquisition& settings) = 0;
  // One software trigger (trigger: software); for hardware triggering it only marks the time
  // (buffers completed before it are late answers and are dropped by Next).
  virtual void Trigger() = 0;
  // The next buffer, waiting at most timeout_s.
  virtual Grab Next(double timeout_s) = 0;
  virtual void Stop() = 0;
  virtual CameraCounters counters() const = 0;
};

// GigE Vision cameras on the network (Aravis discovery). Empty when there are none.
std::vector<CameraInfo> ListCameras();
// Opens the camera with this serial number (discovery first). Throws CameraError naming
// `rig_camera_id` and the serial when it is not found or cannot be opened.
// `known`: a discovery result to look the serial up in first (discovery takes ~1 s); empty:
// discover.
std::unique_ptr<CameraSource> OpenCamera(const std::string& rig_camera_id,
                                         const std::string& serial,
                                         std::span<const CameraInfo> known = {});

}  // namespace tubescope
