#include "acquisition/live/streamed_frames.h"

#include <opencv2/imgcodecs.hpp>

#include "core/util/error.h"

namespace tubescope {

StreamedFrames::StreamedFrames(std::vector<std::filesystem::path> files, std::size_t ahead)
    : files_(std::move(files)), ahead_(std::max<std::size_t>(ahead, 1)) {
  if (files_.empty()) throw Error("fake camera: no frames to serve");
  cv::Mat first = Read(0);
  if (first.empty()) throw Error(files_[0].string() + ": cannot read the image");
  size_ = first.size();
  frames_[0] = std::move(first);
  reader_ = std::thread([this] { Prefetch(); });
}

StreamedFrames::~StreamedFrames() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  reader_.join();
}

cv::Mat StreamedFrames::Read(std::size_t index) {
  return cv::imread(files_[index].string(), cv::IMREAD_GRAYSCALE);
}

cv::Mat StreamedFrames::Frame(std::uint64_t n) {
  std::unique_lock<std::mutex> lock(mutex_);
  wanted_ = n;
  // Frames before n are not served again until the sequence loops: dropped.
  frames_.erase(frames_.begin(), frames_.lower_bound(n));
  auto it = frames_.find(n);
  cv::Mat m;
  if (it != frames_.end()) {
    m = it->second;
  } else {
    lock.unlock();  // not decoded ahead (the first frames, or a jump): read it now
    m = Read(static_cast<std::size_t>(n % files_.size()));
    lock.lock();
    if (m.empty()) {
      error_ = files_[n % files_.size()].string() + ": cannot read the image";
    } else if (wanted_ == n) {
      frames_[n] = m;
    }
  }
  wake_.notify_all();
  return m;
}

void StreamedFrames::Prefetch() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    std::uint64_t next = wanted_;
    while (next <= wanted_ + ahead_ && frames_.count(next)) ++next;
    if (next > wanted_ + ahead_) {
      wake_.wait(lock);
      continue;
    }
    lock.unlock();
    cv::Mat m = Read(static_cast<std::size_t>(next % files_.size()));
    lock.lock();
    if (m.empty()) {
      error_ = files_[next % files_.size()].string() + ": cannot read the image";
      if (!stop_) wake_.wait(lock);  // until the next frame is asked for (stop_: held lock)
      continue;
    }
    if (next >= wanted_ && next <= wanted_ + ahead_) frames_[next] = std::move(m);
  }
}

std::size_t StreamedFrames::held() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return frames_.size();
}

std::string StreamedFrames::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

}  // namespace tubescope
