#include "acquisition/live/test_shot.h"

#include <algorithm>
#include <future>
#include <memory>
#include <vector>

namespace tubescope {

TestShot TakeTestShot(const Rig& rig, const CameraFactory& factory) {
  struct Opened {
    std::unique_ptr<CameraSource> source;
    std::string error;
  };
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

  TestShot shot;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    if (!cams[i].source) shot.failures[rig.cameras[i].id] = cams[i].error;
  }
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
    try {
      cams[i].source->Stop();
    } catch (const std::exception&) {
    }
  }
  if (stamps.size() > 1) {
    const auto [lo, hi] = std::minmax_element(stamps.begin(), stamps.end());
    shot.skew_ms = static_cast<double>(*hi - *lo) / 1e6;
  }
  return shot;
}

}  // namespace tubescope
