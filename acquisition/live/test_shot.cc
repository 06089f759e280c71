#include "acquisition/live/test_shot.h"

#include <algorithm>
#include <chrono>
#include <thread>
#include <future>
#include <memory>
#include <vector>

namespace tubescope {

namespace {

struct Opened {
  std::unique_ptr<CameraSource> source;
  std::string error;
};

// One trigger of every open camera and one buffer each.
TestShot Shoot(const Rig& rig, std::vector<Opened>& cams) {
  TestShot shot;
  for (Opened& c : cams) {
    if (!c.source) continue;
    try {
      c.source->Trigger();
    } catch (const std::exception& e) {
      c.error = e.what();
    }
  }
  std::vector<std::uint64_t> stamps;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    if (!cams[i].source) continue;
    const std::string& id = rig.cameras[i].id;
    const Grab g = cams[i].source->Next(rig.acquisition.timeout_s);
    if (g.status == GrabStatus::kOk) {
      shot.images[id] = g.image;
      stamps.push_back(g.host_timestamp_ns);
    } else {
      shot.failures[id] = ToString(g.status) + (g.message.empty() ? "" : ": " + g.message);
    }
  }
  if (stamps.size() > 1) {
    const auto [lo, hi] = std::minmax_element(stamps.begin(), stamps.end());
    shot.skew_ms = static_cast<double>(*hi - *lo) / 1e6;
  }
  return shot;
}

}  // namespace

TestShot TakeTestShot(const Rig& rig, const CameraFactory& factory) {
  // Opening (discovery) takes a while per camera: in parallel, as the recorder does.
  std::vector<std::future<Opened>> opening;
  for (const Camera& cam : rig.cameras) {
    opening.push_back(std::async(std::launch::async, [&factory, &rig, cam] {
      Opened o;
      try {
        o.source = factory(cam);
        o.source->Start(rig.acquisition);
      } catch (const std::exception& e) {
        o.source.reset();
        o.error = e.what();
      }
      return o;
    }));
  }
  std::vector<Opened> cams;
  for (auto& f : opening) cams.push_back(f.get());

  // As the recorder: cameras drop a trigger that arrives while their acquisition starts.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // A second attempt when a camera's buffer was incomplete or late (one bad buffer is not a
  // faulty camera; two in a row are reported).
  const auto open = static_cast<std::size_t>(
      std::count_if(cams.begin(), cams.end(), [](const Opened& c) { return c.source != nullptr; }));
  TestShot shot;
  for (int attempt = 0; attempt < 2; ++attempt) {
    shot = Shoot(rig, cams);
    if (shot.images.size() == open) break;
  }
  // The skew: the median of three shots. The arrival spread of four large buffers sharing a
  // link jitters (a shot in ~50 goes over 100 ms on loopback); a sync fault shows every time.
  if (shot.images.size() == open && open > 1) {
    std::vector<double> skews = {shot.skew_ms};
    for (int extra = 0; extra < 2; ++extra) {
      const TestShot again = Shoot(rig, cams);
      if (again.images.size() == open) skews.push_back(again.skew_ms);
    }
    std::sort(skews.begin(), skews.end());
    shot.skew_ms = skews[skews.size() / 2];
  }
  for (std::size_t i = 0; i < cams.size(); ++i) {
    if (!cams[i].source) {
      shot.failures[rig.cameras[i].id] = cams[i].error;
      continue;
    }
    try {
      cams[i].source->Stop();
    } catch (const std::exception&) {
    }
  }
  return shot;
}

}  // namespace tubescope
