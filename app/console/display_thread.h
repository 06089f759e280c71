// The console's display stage: a thread that turns the record's state into a Snapshot
// (reading images, meshes and the database takes tens of milliseconds) and runs the
// go/no-go checks, so the GUI thread only paints. Requests coalesce: while one snapshot is
// read, newer requests replace each other. Internal to app/console; no Qt here.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "app/console/snapshot.h"

namespace tubescope::console {

class DisplayThread {
 public:
  using Clock = std::chrono::steady_clock;
  // `deliver` runs on the display thread with each snapshot and the time the newest frame it
  // was asked for was measured (when the request came from a measurement).
  using Deliver = std::function<void(Snapshot, std::optional<Clock::time_point>)>;
  DisplayThread(std::filesystem::path record_dir, Deliver deliver);
  ~DisplayThread();  // as Stop()
  DisplayThread(const DisplayThread&) = delete;
  DisplayThread& operator=(const DisplayThread&) = delete;

  // `images`: a new shot's images in memory (live mode), when there are.
  void Refresh(std::optional<int> at_frame, std::optional<Clock::time_point> measured_at,
               LiveHealth health, ShotImages images = {});
  void Run(std::function<void()> job);  // e.g. the go/no-go checks, after any refresh
  // Finishes the job in progress and ends the thread; later requests are dropped.
  void Stop();

 private:
  void Loop();

  SnapshotReader reader_;
  Deliver deliver_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool quit_ = false, pending_ = false;
  std::optional<int> at_frame_;
  std::optional<Clock::time_point> measured_at_;
  LiveHealth health_;
  ShotImages images_;
  std::deque<std::function<void()>> jobs_;
  std::string last_error_;  // the display thread's own
  std::thread thread_;
};

}  // namespace tubescope::console
