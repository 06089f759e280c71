// `tubescope fake-cameras`: a record's frames served through four GigE Vision fake cameras on
// loopback, so a lab can rehearse a test (and the tests run the live path) over
// real GVCP/GVSP without the rig.
#include <CLI/CLI.hpp>

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <thread>

#include <fmt/core.h>

#include "acquisition/live/fake_camera.h"
#include "acquisition/live/loopback_addresses.h"
#include "acquisition/live/streamed_frames.h"
#include "app/commands.h"
#include "app/stop_signal.h"
#include "core/record/test_record.h"
#include "core/util/error.h"

namespace tubescope::app {
namespace {
namespace fs = std::filesystem;

struct Args {
  std::string record;
  double interval = 0.;
  double lost_packets = 0.;
  double duration = 0.;
};

// Every camera's image files of the record's complete frames, in index order, read as they
// are served (StreamedFrames).
std::map<std::string, std::shared_ptr<StreamedFrames>> StreamSequences(const TestRecord& record) {
  std::map<std::string, std::vector<fs::path>> files;
  for (const FrameEntry& e : record.Frames()) {
    if (!e.missing.empty()) continue;
    for (const Camera& c : record.rig().cameras)
      files[c.id].push_back(record.frame_image(e.frame, c.id));
  }
  if (files.empty()) throw Error(record.index_csv().string() + ": no complete frame to serve");
  std::map<std::string, std::shared_ptr<StreamedFrames>> seq;
  for (auto& [camera, list] : files)
    seq[camera] = std::make_shared<StreamedFrames>(std::move(list));
  return seq;
}

void PrintAcquisitionBlock(const TestRecord& record, const cv::Size& size,
                           const std::vector<std::unique_ptr<FakeGigECamera>>& cams) {
  std::printf("# rig.yaml for these cameras: the record's rig.yaml with this acquisition block\n");
  std::printf("cameras:\n");
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const Camera& c = record.rig().cameras[i];
    std::printf("   - { id: %s, pair: %s, side: %s, serial: \"%s\" }   # fake camera at %s\n",
                c.id.c_str(), c.pair.c_str(), c.side == Side::kLeft ? "left" : "right",
                cams[i]->serial().c_str(), cams[i]->address().c_str());
  }
  std::printf(
      "acquisition:\n   interval_s: 1.\n   pixel_format: Mono8\n   trigger: software\n"
      "   width: %d\n   height: %d\n   timeout_s: 2.\n",
      size.width, size.height);
  std::fflush(stdout);
}

int Serve(const Args& a) {
  const TestRecord record = TestRecord::Open(a.record);
  const auto sequences = StreamSequences(record);
  std::vector<std::string> addresses;
  for (std::size_t i = 0; i < record.rig().cameras.size(); ++i) {
    addresses.push_back(FakeCameraAddress(static_cast<int>(i)));
  }
  const LoopbackAddresses lo(addresses);
  if (!lo.error().empty()) throw Error(lo.error());
  StopOnSignal stop;
  std::vector<std::unique_ptr<FakeGigECamera>> cams;
  const std::size_t frames = sequences.begin()->second->size();
  for (std::size_t i = 0; i < record.rig().cameras.size(); ++i) {
    const Camera& c = record.rig().cameras[i];
    cams.push_back(std::make_unique<FakeGigECamera>(addresses[i], c.serial));
    if (a.lost_packets > 0.) cams.back()->SetLostPacketRatio(a.lost_packets);
    // Without --interval each camera serves the next frame at every trigger.
    if (a.interval <= 0.) cams.back()->SetSequence(sequences.at(c.id));
  }
  PrintAcquisitionBlock(record, sequences.begin()->second->image_size(), cams);
  std::fprintf(stderr, "serving %zu frames of %s %s; Ctrl-C stops\n", frames,
               record.root().string().c_str(),
               a.interval > 0. ? fmt::format("(next frame every {:g} s)", a.interval).c_str()
                               : "(the next frame at every trigger, looping)");
  const auto start = std::chrono::steady_clock::now();
  std::size_t shown = static_cast<std::size_t>(-1);
  while (!g_stop) {
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (a.duration > 0. && t >= a.duration) break;
    if (a.interval > 0.) {
      const std::size_t k = static_cast<std::size_t>(t / a.interval) % frames;
      if (k != shown) {
        for (std::size_t i = 0; i < cams.size(); ++i) {
          StreamedFrames& f = *sequences.at(record.rig().cameras[i].id);
          const cv::Mat image = f.Frame(k);
          if (image.empty()) throw Error(f.error());
          cams[i]->SetImage(image);
        }
        shown = k;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::string sent;
  for (const auto& c : cams) sent += fmt::format(" {}:{}", c->serial(), c->frames_sent());
  std::fprintf(stderr, "frames sent per camera:%s\n", sent.c_str());
  return 0;
}

}  // namespace

void RegisterFakeCameras(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "fake-cameras",
      "Serve a record's frames through GigE Vision fake cameras on loopback (127.0.0.1-4, one "
      "per rig camera, with the rig's serial numbers), for rehearsing a test with `acquire` or "
      "`monitor` without the rig; prints the rig.yaml block to use (docs/acquisition.md)");
  cmd->footer(
      "Adds the loopback addresses it needs (root) and removes them at exit. The record's "
      "complete frames are read from disk as they are served, a few decoded ahead per camera "
      "(memory stays bounded however long the record); any image size (5 MP and more).");
  auto a = std::make_shared<Args>();
  cmd->add_option("--record", a->record, "Record whose frames to serve")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--interval", a->interval,
                  "Advance to the next frame every S seconds (default: at every trigger)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--lost-packets", a->lost_packets,
                  "Fraction of GVSP packets each camera drops (0..1; resent on request)")
      ->check(CLI::Range(0., 1.));
  cmd->add_option("--duration", a->duration, "Stop after S seconds (default: until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([&action, a] { action = [a] { return Serve(*a); }; });
}

}  // namespace tubescope::app
