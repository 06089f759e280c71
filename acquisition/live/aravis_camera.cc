// GigE Vision cameras through Aravis 0.8 (the only file with arv.h besides fake_camera.cc).
#include <arv.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <mutex>

#include <fmt/core.h>

#include "acquisition/live/camera_source.h"
#include "acquisition/live/host_interfaces.h"
#include "core/util/log.h"

namespace tubescope {

CameraError::CameraError(const std::string& camera, const std::string& feature,
                         const std::string& what)
    : Error(feature.empty() ? fmt::format("camera {}: {}", camera, what)
                            : fmt::format("camera {}: feature {}: {}", camera, feature, what)),
      camera_(camera),
      feature_(feature) {}

std::string ToString(GrabStatus s) {
  switch (s) {
    case GrabStatus::kOk:
      return "ok";
    case GrabStatus::kTimeout:
      return "timeout";
    case GrabStatus::kIncomplete:
      return "incomplete";
    case GrabStatus::kLost:
      return "lost";
  }
  return "?";
}

namespace {

// What an incomplete buffer's status means, for the shot's log and the camera's last error.
std::string BufferStatusText(ArvBufferStatus st, guint retention_us) {
  switch (st) {
    case ARV_BUFFER_STATUS_TIMEOUT:
      return fmt::format(
          "packets still missing when none had come for the frame retention ({} ms; rig.yaml "
          "acquisition.frame_retention_ms): lost on the way and not resent in time",
          retention_us / 1000u);
    case ARV_BUFFER_STATUS_MISSING_PACKETS:
      return "packets missing (a later frame arrived first)";
    case ARV_BUFFER_STATUS_WRONG_PACKET_ID:
      return "a packet of another frame in the buffer";
    case ARV_BUFFER_STATUS_SIZE_MISMATCH:
      return "the image did not fit the buffer (the camera's payload size changed)";
    case ARV_BUFFER_STATUS_ABORTED:
      return "the acquisition was stopped while the frame was filling";
    default:
      return fmt::format("buffer status {}", static_cast<int>(st));
  }
}

std::mutex& DiscoveryMutex() {  // Aravis' device list is global; opening cameras too
  static std::mutex m;
  return m;
}

std::string Str(const char* s) { return s ? s : ""; }

// Throws CameraError when `error` is set (and frees it).
void Check(GError* error, const std::string& camera, const std::string& feature) {
  if (!error) return;
  const std::string message = error->message ? error->message : "unknown Aravis error";
  g_error_free(error);
  throw CameraError(camera, feature, message);
}

// The camera opened through the host address whose subnet holds it (host_interfaces.h says
// why); by Aravis' device id when no host address does (or it is not a GigE Vision camera).
// One at a time, as Aravis' own open by id is: parsing cameras' GenICam files in parallel
// races in GObject's type set-up.
ArvCamera* OpenOnItsInterface(const CameraInfo& info, GError** error) {
  std::lock_guard<std::mutex> lock(DiscoveryMutex());
  const auto host = HostAddressFor(info.address, HostIpv4Addresses());
  if (!host) return arv_camera_new(info.device_id.c_str(), error);
  GInetAddress* interface_address = g_inet_address_new_from_string(host->c_str());
  GInetAddress* device_address = g_inet_address_new_from_string(info.address.c_str());
  ArvDevice* device = arv_gv_device_new(interface_address, device_address, error);
  g_object_unref(interface_address);
  g_object_unref(device_address);
  if (!device) return nullptr;
  ArvCamera* camera = arv_camera_new_with_device(device, error);
  g_object_unref(device);  // the camera holds its own reference
  return camera;
}

class AravisCamera : public CameraSource {
 public:
  AravisCamera(std::string rig_id, CameraInfo info)
      : name_(std::move(rig_id)), info_(std::move(info)) {
    GError* error = nullptr;
    camera_ = OpenOnItsInterface(info_, &error);
    if (!camera_ && !error) {
      throw CameraError(Label(), "", "Aravis could not open " + info_.device_id);
    }
    Check(error, Label(), "");
    ArvDevice* device = arv_camera_get_device(camera_);
    if (ARV_IS_GV_DEVICE(device) && !arv_gv_device_is_controller(ARV_GV_DEVICE(device))) {
      g_object_unref(camera_);
      camera_ = nullptr;
      throw CameraError(Label(), "",
                        "another program has control of the camera (or one that was killed: "
                        "the camera frees it after its heartbeat timeout, a few seconds)");
    }
    lost_handler_ =
        g_signal_connect(device, "control-lost", G_CALLBACK(&AravisCamera::OnControlLost), this);
  }

  ~AravisCamera() override {
    if (!camera_) return;
    Stop();
    if (camera_) {
      g_signal_handler_disconnect(arv_camera_get_device(camera_), lost_handler_);
      g_object_unref(camera_);
    }
  }

  const CameraInfo& info() const override { return info_; }

  void Start(const Acquisition& a) override {
    GError* error = nullptr;
    const std::string cam = Label();
    // A camera left streaming (e.g. by a killed acquisition) keeps its old stream settings
    // until its acquisition restarts: stop it first.
    arv_camera_stop_acquisition(camera_, &error);
    if (error) {
      g_error_free(error);
      error = nullptr;
    }
    arv_camera_set_acquisition_mode(camera_, ARV_ACQUISITION_MODE_CONTINUOUS, &error);
    Check(error, cam, "AcquisitionMode");
    arv_camera_set_pixel_format_from_string(camera_, a.pixel_format.c_str(), &error);
    Check(error, cam, "PixelFormat");
    if (a.width || a.height) {
      gint x = 0, y = 0, w = 0, h = 0;
      arv_camera_get_region(camera_, &x, &y, &w, &h, &error);
      Check(error, cam, "Width/Height");
      arv_camera_set_region(camera_, 0, 0, a.width.value_or(w), a.height.value_or(h), &error);
      Check(error, cam, "Width/Height");
      arv_camera_get_region(camera_, &x, &y, &w, &h, &error);
      Check(error, cam, "Width/Height");
      if ((a.width && w != *a.width) || (a.height && h != *a.height)) {
        throw CameraError(cam, "Width/Height",
                          fmt::format("asked for {}x{}, the camera set {}x{}", a.width.value_or(w),
                                      a.height.value_or(h), w, h));
      }
    }
    if (a.exposure_us) {
      arv_camera_set_exposure_time(camera_, *a.exposure_us, &error);
      Check(error, cam, "ExposureTime");
    }
    if (a.gain_db) {
      arv_camera_set_gain(camera_, *a.gain_db, &error);
      Check(error, cam, "Gain");
    }
    hardware_ = a.trigger == "hardware";
    arv_camera_set_trigger(camera_, hardware_ ? a.trigger_line.c_str() : "Software", &error);
    Check(error, cam, hardware_ ? "TriggerSource=" + a.trigger_line : "TriggerSource=Software");
    if (arv_camera_is_gv_device(camera_)) {
      if (a.packet_size) {
        arv_camera_gv_set_packet_size(camera_, *a.packet_size, &error);
        Check(error, cam, "GevSCPSPacketSize");
      } else {
        arv_camera_gv_auto_packet_size(camera_, &error);
        Check(error, cam, "GevSCPSPacketSize");
      }
    }
    const guint payload = arv_camera_get_payload(camera_, &error);
    Check(error, cam, "PayloadSize");
    stream_ = arv_camera_create_stream(camera_, nullptr, nullptr, &error);
    if (!stream_ && !error) throw CameraError(cam, "", "Aravis could not create a stream");
    Check(error, cam, "stream");
    if (ARV_IS_GV_STREAM(stream_)) {
      if (a.socket_buffer_bytes) {
        g_object_set(stream_, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED,
                     "socket-buffer-size", *a.socket_buffer_bytes, nullptr);
      } else {
        g_object_set(stream_, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_AUTO, nullptr);
      }
      g_object_set(stream_, "packet-resend", ARV_GV_STREAM_PACKET_RESEND_ALWAYS, nullptr);
      if (a.frame_retention_ms) {
        g_object_set(stream_, "frame-retention", static_cast<guint>(*a.frame_retention_ms) * 1000u,
                     nullptr);
      }
      g_object_get(stream_, "frame-retention", &retention_us_, nullptr);
    }
    for (int i = 0; i < 8; ++i) arv_stream_push_buffer(stream_, arv_buffer_new(payload, nullptr));
    arv_camera_start_acquisition(camera_, &error);
    Check(error, cam, "AcquisitionStart");
    payload_ = payload;
    started_ = true;
  }

  void Trigger() override {
    if (!started_) return;
    // Buffers already waiting are late answers to an earlier trigger (that Next gave up on):
    // back to the queue, so the next buffer popped belongs to this trigger.
    while (ArvBuffer* stale = arv_stream_try_pop_buffer(stream_)) {
      ++late_buffers_;
      arv_stream_push_buffer(stream_, stale);
    }
    trigger_ns_ = static_cast<std::uint64_t>(g_get_real_time()) * 1000u;
    if (hardware_) return;
    GError* error = nullptr;
    arv_camera_software_trigger(camera_, &error);
    Check(error, Label(), "TriggerSoftware");
  }

  Grab Next(double timeout_s) override {
    Grab g;
    if (lost_) {
      g.status = GrabStatus::kLost;
      g.message = "control of the camera was lost";
      return g;
    }
    // A buffer still "cleared" was never filled (seen on the first pop after a restart of the
    // stream): it goes back to the queue and the wait goes on until the deadline.
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::microseconds(static_cast<std::int64_t>(timeout_s * 1e6));
    ArvBuffer* buffer = nullptr;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::microseconds>(
                            deadline - std::chrono::steady_clock::now())
                            .count();
      if (left <= 0) break;
      buffer = arv_stream_timeout_pop_buffer(stream_, static_cast<guint64>(left));
      if (!buffer) break;
      // Also dropped: a buffer completed before this trigger was sent (a late answer).
      const bool stale = arv_buffer_get_status(buffer) == ARV_BUFFER_STATUS_SUCCESS &&
                         arv_buffer_get_system_timestamp(buffer) + 1000000u < trigger_ns_;
      if (stale) ++late_buffers_;
      if (!stale && arv_buffer_get_status(buffer) != ARV_BUFFER_STATUS_CLEARED) break;
      arv_stream_push_buffer(stream_, buffer);
      buffer = nullptr;
    }
    if (!buffer) {
      g.status = lost_ ? GrabStatus::kLost : GrabStatus::kTimeout;
      g.message = fmt::format("no buffer within {:g} s", timeout_s);
      return g;
    }
    const ArvBufferStatus st = arv_buffer_get_status(buffer);
    if (st != ARV_BUFFER_STATUS_SUCCESS) {
      g.status = GrabStatus::kIncomplete;
      g.message = BufferStatusText(st, retention_us_);
    } else {
      const int w = arv_buffer_get_image_width(buffer), h = arv_buffer_get_image_height(buffer);
      const ArvPixelFormat pf = arv_buffer_get_image_pixel_format(buffer);
      std::size_t size = 0;
      const void* data = arv_buffer_get_image_data(buffer, &size);
      const int type = pf == ARV_PIXEL_FORMAT_MONO_16 ? CV_16UC1 : CV_8UC1;
      const std::size_t need = static_cast<std::size_t>(w) * h * (type == CV_16UC1 ? 2 : 1);
      if ((pf != ARV_PIXEL_FORMAT_MONO_8 && pf != ARV_PIXEL_FORMAT_MONO_16) || size < need) {
        g.status = GrabStatus::kIncomplete;
        g.message = fmt::format("unexpected buffer: pixel format 0x{:08x}, {} bytes for {}x{}",
                                static_cast<unsigned>(pf), size, w, h);
      } else {
        g.status = GrabStatus::kOk;
        cv::Mat(h, w, type, const_cast<void*>(data)).copyTo(g.image);
        g.camera_timestamp_ns = arv_buffer_get_timestamp(buffer);
        g.host_timestamp_ns = arv_buffer_get_system_timestamp(buffer);
        bytes_ += need;
      }
    }
    arv_stream_push_buffer(stream_, buffer);
    return g;
  }

  void Stop() override {
    if (!started_) return;
    started_ = false;
    GError* error = nullptr;
    arv_camera_stop_acquisition(camera_, &error);
    if (error) {
      log::Warn("camera {}: stopping acquisition: {}", Label(), error->message);
      g_error_free(error);
    }
    if (stream_) {
      g_object_unref(stream_);
      stream_ = nullptr;
    }
  }

  CameraCounters counters() const override {
    CameraCounters c;
    c.bytes = bytes_;
    c.late_buffers = late_buffers_;
    if (stream_) {
      guint64 completed = 0, failures = 0, underruns = 0;
      arv_stream_get_statistics(stream_, &completed, &failures, &underruns);
      c.completed = completed;
      c.failures = failures;
      c.underruns = underruns;
      if (ARV_IS_GV_STREAM(stream_)) {
        guint64 resent = 0, missing = 0;
        arv_gv_stream_get_statistics(ARV_GV_STREAM(stream_), &resent, &missing);
        c.resent_packets = resent;
        c.missing_packets = missing;
      }
    }
    return c;
  }

 private:
  static void OnControlLost(ArvDevice*, gpointer self) {
    static_cast<AravisCamera*>(self)->lost_ = true;
  }
  std::string Label() const {
    return name_.empty() ? info_.serial : fmt::format("{} (serial {})", name_, info_.serial);
  }

  std::string name_;
  CameraInfo info_;
  ArvCamera* camera_ = nullptr;
  ArvStream* stream_ = nullptr;
  gulong lost_handler_ = 0;
  std::atomic<bool> lost_{false};
  bool started_ = false, hardware_ = false;
  guint payload_ = 0;
  guint retention_us_ = 0;  // the GVSP stream's frame retention (0: not a GigE Vision stream)
  std::uint64_t bytes_ = 0, late_buffers_ = 0, trigger_ns_ = 0;
};

}  // namespace

std::vector<CameraInfo> ListCameras() {
  std::lock_guard<std::mutex> lock(DiscoveryMutex());
  arv_update_device_list();
  std::vector<CameraInfo> out;
  const unsigned n = arv_get_n_devices();
  for (unsigned i = 0; i < n; ++i) {
    CameraInfo c;
    c.device_id = Str(arv_get_device_id(i));
    c.vendor = Str(arv_get_device_vendor(i));
    c.model = Str(arv_get_device_model(i));
    c.serial = Str(arv_get_device_serial_nbr(i));
    c.address = Str(arv_get_device_address(i));
    if (Str(arv_get_device_protocol(i)) != "GigEVision") continue;
    out.push_back(c);
  }
  return out;
}

std::unique_ptr<CameraSource> OpenCamera(const std::string& rig_camera_id,
                                         const std::string& serial,
                                         std::span<const CameraInfo> known) {
  for (const CameraInfo& c : known) {
    if (c.serial == serial) return std::make_unique<AravisCamera>(rig_camera_id, c);
  }
  for (const CameraInfo& c : ListCameras()) {
    if (c.serial == serial) return std::make_unique<AravisCamera>(rig_camera_id, c);
  }
  throw CameraError(rig_camera_id, "",
                    "no GigE Vision camera with serial " + serial +
                        " on the network (`tubescope cameras` lists what is there)");
}

}  // namespace tubescope
