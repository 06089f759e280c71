#include "acquisition/live/fake_camera.h"

#include <arv.h>

#include <opencv2/core.hpp>

#include <cstring>
#include <utility>

#include "acquisition/live/streamed_frames.h"
#include "core/util/error.h"

namespace tubescope {

struct FakeGigECamera::Impl {
  ArvGvFakeCamera* camera = nullptr;
  std::mutex mutex;
  cv::Mat image;
  std::vector<cv::Mat> sequence;             // when not empty: frame n is sequence[n % size]
  std::shared_ptr<StreamedFrames> streamed;  // else when set: frame n is its Frame(n)
  std::uint64_t sent = 0;

  // Aravis calls this from the fake camera's thread for every frame it sends.
  static void Fill(ArvBuffer* buffer, void* data, guint32, guint32, ArvPixelFormat) {  // NOLINT
    auto* self = static_cast<Impl*>(data);
    // The part's size is only set after this callback: the buffer holds the camera's payload.
    std::size_t size = 0;
    auto* out =
        static_cast<unsigned char*>(const_cast<void*>(arv_buffer_get_image_data(buffer, &size)));
    const int w = arv_buffer_get_image_width(buffer), h = arv_buffer_get_image_height(buffer);
    std::lock_guard<std::mutex> lock(self->mutex);
    if (!out || w <= 0 || h <= 0) return;
    if (!self->sequence.empty()) {
      self->image = self->sequence[self->sent % self->sequence.size()];
    } else if (self->streamed) {
      self->image = self->streamed->Frame(self->sent);
    }
    ++self->sent;
    const std::size_t need = static_cast<std::size_t>(w) * h;
    if (need > arv_fake_camera_get_payload(arv_gv_fake_camera_get_fake_camera(self->camera))) {
      return;
    }
    if (self->image.cols == w && self->image.rows == h && self->image.isContinuous()) {
      std::memcpy(out, self->image.data, need);
    } else {
      // Size mismatch (the client did not set Width/Height as expected): a recognisable
      // pattern instead of the image, so a test comparing bytes fails loudly.
      for (std::size_t i = 0; i < need; ++i) out[i] = static_cast<unsigned char>(i % 251);
    }
  }
};

FakeGigECamera::FakeGigECamera(const std::string& address, const std::string& serial)
    : address_(address), serial_(serial), impl_(std::make_unique<Impl>()) {
  impl_->camera = arv_gv_fake_camera_new(address.c_str(), serial.c_str());
  if (!impl_->camera || !arv_gv_fake_camera_is_running(impl_->camera)) {
    if (impl_->camera) g_object_unref(impl_->camera);
    impl_->camera = nullptr;
    throw Error("fake GigE Vision camera " + serial + ": cannot listen on " + address +
                " (is the address on an interface, e.g. `ip addr add " + address +
                "/8 dev lo`? is port 3956 on it free?)");
  }
  arv_fake_camera_set_fill_pattern(arv_gv_fake_camera_get_fake_camera(impl_->camera), &Impl::Fill,
                                   impl_.get());
}

FakeGigECamera::~FakeGigECamera() {
  if (impl_ && impl_->camera) g_object_unref(impl_->camera);
}

void FakeGigECamera::SetImage(const cv::Mat& mono8) {
  if (mono8.type() != CV_8UC1) throw Error("fake camera " + serial_ + ": expected a Mono8 image");
  FitSensor(mono8.size());
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->image = mono8.clone();
  impl_->sequence.clear();
  impl_->streamed.reset();
}

void FakeGigECamera::SetSequence(std::vector<cv::Mat> mono8) {
  for (const cv::Mat& m : mono8) {
    if (m.type() != CV_8UC1) throw Error("fake camera " + serial_ + ": expected Mono8 images");
    FitSensor(m.size());
  }
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->sequence = std::move(mono8);
  impl_->streamed.reset();
  impl_->sent = 0;
}

void FakeGigECamera::SetSequence(std::shared_ptr<StreamedFrames> frames) {
  if (!frames) throw Error("fake camera " + serial_ + ": no frames");
  FitSensor(frames->image_size());
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->sequence.clear();
  impl_->streamed = std::move(frames);
  impl_->sent = 0;
}

void FakeGigECamera::FitSensor(const cv::Size& size) {
  ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(impl_->camera);
  const std::pair<guint32, int> sides[2] = {{ARV_FAKE_CAMERA_REGISTER_SENSOR_WIDTH, size.width},
                                            {ARV_FAKE_CAMERA_REGISTER_SENSOR_HEIGHT, size.height}};
  for (const auto& [address, need] : sides) {
    guint32 now = 0;
    if (arv_fake_camera_read_register(fake, address, &now) && now < static_cast<guint32>(need)) {
      arv_fake_camera_write_register(fake, address, static_cast<guint32>(need));
    }
  }
}

std::uint64_t FakeGigECamera::frames_sent() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->sent;
}

void FakeGigECamera::SetLostPacketRatio(double ratio) {
  GObjectClass* klass = G_OBJECT_GET_CLASS(impl_->camera);
  GParamSpec* spec = g_object_class_find_property(klass, "gvsp-lost-ratio");
  if (!spec) throw Error("this Aravis build's fake camera has no gvsp-lost-ratio property");
  g_object_set(impl_->camera, "gvsp-lost-ratio", ratio, nullptr);
}

}  // namespace tubescope
