// One camera's frames of a record, read from disk as they are served rather than held all in
// memory: frame n of the sequence is file n % size (looping), and a thread of its own keeps the
// next few decoded ahead of the one asked for, so serving a frame costs a lookup, not a decode
// (a 5 MP PNG takes tens of milliseconds). Memory: at most `ahead` + 1 frames.
#pragma once

#include <opencv2/core/mat.hpp>

#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace tubescope {

class StreamedFrames {
 public:
  // `files`: the camera's images in serving order (Mono8 once read: any PNG or TIFF OpenCV
  // reads, converted to grey). Reads the first at once; throws Error naming the file when it
  // cannot be read, or when `files` is empty.
  explicit StreamedFrames(std::vector<std::filesystem::path> files, std::size_t ahead = 3);
  ~StreamedFrames();
  StreamedFrames(const StreamedFrames&) = delete;
  StreamedFrames& operator=(const StreamedFrames&) = delete;

  // Frame n (file n % size()), decoded ahead or read now; thread-safe. A file that cannot be
  // read later (removed while serving) gives an empty Mat and `error()` names it.
  cv::Mat Frame(std::uint64_t n);
  std::size_t size() const { return files_.size(); }
  cv::Size image_size() const { return size_; }
  std::size_t held() const;  // frames decoded and kept now (at most ahead + 1)
  std::string error() const;

 private:
  void Prefetch();  // the reader thread
  cv::Mat Read(std::size_t index);

  std::vector<std::filesystem::path> files_;
  std::size_t ahead_;
  cv::Size size_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::uint64_t, cv::Mat> frames_;  // by sequence number
  std::uint64_t wanted_ = 0;                 // the last frame asked for
  bool stop_ = false;
  std::string error_;
  std::thread reader_;
};

}  // namespace tubescope
