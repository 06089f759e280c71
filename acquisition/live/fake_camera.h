// Aravis' GigE Vision fake camera (ArvGvFakeCamera) serving our own images, in-process, on a
// loopback address: the live tests and the soak bench put four of them on 127.0.0.1-4 so
// acquisition runs over real GVCP/GVSP. arv.h stays inside fake_camera.cc.
#pragma once

#include <opencv2/core/mat.hpp>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace tubescope {

class StreamedFrames;  // acquisition/live/streamed_frames.h

class FakeGigECamera {
 public:
  // Listens on `address` (an IPv4 address of a local interface) with this serial number.
  // Throws Error when Aravis cannot start it (address not on an interface, port in use).
  FakeGigECamera(const std::string& address, const std::string& serial);
  ~FakeGigECamera();
  FakeGigECamera(const FakeGigECamera&) = delete;
  FakeGigECamera& operator=(const FakeGigECamera&) = delete;

  // The image every following shot delivers (Mono8, any size: the camera's sensor grows to
  // fit it from 2048 x 2048; the client must set Width/Height to match, as rig.yaml
  // acquisition.width/height do). Thread-safe.
  void SetImage(const cv::Mat& mono8);
  // A sequence instead: the n-th frame the camera sends is images[n % size] (four cameras
  // given the same sequence stay in step as long as each gets every trigger). Thread-safe.
  void SetSequence(std::vector<cv::Mat> mono8);
  // The same, read from disk as the frames are sent (StreamedFrames): memory stays bounded
  // however long the record. Thread-safe.
  void SetSequence(std::shared_ptr<StreamedFrames> frames);
  std::uint64_t frames_sent() const;
  // Fraction (0..1) of GVSP packets the camera drops (the client must ask for resends).
  void SetLostPacketRatio(double ratio);
  const std::string& address() const { return address_; }
  const std::string& serial() const { return serial_; }

  struct Impl;  // opaque

 private:
  void FitSensor(const cv::Size& size);  // the sensor at least this large (its registers)
  std::string address_, serial_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tubescope
