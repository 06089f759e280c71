#include "app/console/display_thread.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "core/util/log.h"

namespace tubescope::console {

DisplayThread::DisplayThread(std::filesystem::path record_dir, Deliver deliver)
    : reader_(std::move(record_dir)), deliver_(std::move(deliver)) {
  thread_ = std::thread([this] {
    // As nice as the processing thread: on a 2-core machine the display must not starve
    // the measurements (the GUI thread only paints and keeps its priority).
    setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10);
    Loop();
  });
}

DisplayThread::~DisplayThread() { Stop(); }

void DisplayThread::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void DisplayThread::Refresh(std::optional<int> at_frame,
                            std::optional<Clock::time_point> measured_at, LiveHealth health,
                            ShotImages images) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_ = true;
    if (images.frame >= 0) images_ = std::move(images);
    at_frame_ = at_frame;
    if (measured_at) measured_at_ = measured_at;
    health_ = std::move(health);
  }
  wake_.notify_all();
}

void DisplayThread::Run(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  wake_.notify_all();
}

void DisplayThread::Loop() {
  for (;;) {
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [&] { return quit_ || pending_ || !jobs_.empty(); });
    if (quit_) return;
    if (pending_) {
      pending_ = false;
      const auto at = at_frame_;
      const auto measured = measured_at_;
      measured_at_.reset();
      const LiveHealth health = health_;
      const ShotImages images = images_;  // shared pixels, not copied
      lock.unlock();
      try {
        // A new measurement is shown at once; new camera images follow in the next snapshot.
        Snapshot snap = reader_.Read(at, health, !measured, images);
        if (snap.tiles_pending) {
          std::lock_guard<std::mutex> again(mutex_);
          pending_ = true;
        }
        deliver_(std::move(snap), measured);
      } catch (const std::exception& e) {
        // Read again shortly (a file being replaced, a busy database): the window must catch
        // up with the record even when no new shot or measurement comes to ask for it.
        if (e.what() != last_error_) log::Warn("console: the record could not be read: {}", e.what());
        last_error_ = e.what();
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        std::lock_guard<std::mutex> again(mutex_);
        pending_ = true;
        if (measured) measured_at_ = measured;
      }
      continue;
    }
    auto job = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    try {
      job();
    } catch (const std::exception& e) {
      log::Warn("console: {}", e.what());
    }
  }
}

}  // namespace tubescope::console
