// What the console shows, read from the record and its database: the display
// stage reads what acquisition and processing publish (index.csv, the images, the store,
// the meshes), never their internals, so every mode (live, follow, a finished record) shows
// the same things the same way. No Qt here.
#pragma once

#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "analysis/fields/frame_field.h"
#include "analysis/surface/surface_mesh.h"
#include "app/console/go_no_go.h"
#include "core/database/event_store.h"
#include "core/record/test_record.h"
#include "reports/chart.h"
#include "reports/radial_map_render.h"

namespace tubescope::console {

struct CameraTile {
  std::string id, serial;
  int frame = -1;  // the shot shown
  cv::Mat image;   // BGR, downscaled, saturated pixels red
  ImageFigures figures;
  std::int64_t shots = 0, failures = 0, reconnects = 0;
  bool up = true;  // connection state (live: the recorder's; otherwise from its failures)
  std::string last_error;
};

struct SectionChart {
  double height_mm = 0.;
  std::vector<ChartSeries> series;  // uncorrected, corrected, laser (reports/store_series.h)
};

struct PairDrift {
  std::string pair;
  std::vector<double> t_s, shift_mm;  // |(px, pz)| per measured frame
  double px_mm = 0., pz_mm = 0.;      // the latest
  bool alarm = false;                 // a "moved since calibration" alarm is standing
  std::string message;                // that alarm's (or its clearing's) text
};

struct Snapshot {
  int shots = 0, last_shot = -1;  // indexed shots
  int measured = 0, failed = 0;   // frames done / failed
  int view_frame = -1;            // the frame of the 3D view and the map
  double view_time_s = 0.;
  std::vector<CameraTile> tiles;
  std::vector<SectionChart> diameters;
  std::vector<PairDrift> drift;
  // The banner: the standing "moved since calibration" alarms and the latest measured frame's
  // jumps (rig.yaml drift.alarm_mm, the live path's rule).
  std::vector<std::string> alarms;
  std::vector<Event> events;
  std::shared_ptr<const TriangleMesh> mesh;  // in the first frame's specimen frame
  std::shared_ptr<const FrameField> field;   // the view frame's field (none: not made)
  cv::Mat radial_map;                        // BGR
  BulgePeak peak;
  double range_mm = 1.;  // colour scale: the report's rule (max(1 mm, |largest peak|))
  std::vector<double> sections_mm;
  std::vector<std::pair<int, double>> done_frames;  // (frame, timestamp) for the time slider
  double cursor_time_s = -1.;                       // record mode: the slider's time
  // A tile shows an older shot: the newest one's images were not decoded for this snapshot.
  bool tiles_pending = false;
  // The shown frame's place in the stored loading history ("cycle 4 push +9.55 mm,
  // 14.3 kN"; empty without one or outside it).
  std::string cycle;
  // rig.yaml's virtual gauges and extensometers read off the shown frame's field ("SG1 -310 ±
  // 86 µε  E1 -0.380 ± 0.003 mm"; empty without instruments or a field).
  std::string instruments;
};

// Connection state from the live recorder (camera id -> up), when the console acquires.
using LiveHealth = std::map<std::string, bool>;
// A shot's images in memory: the frame and camera id -> image.
struct ShotImages {
  int frame = -1;
  std::map<std::string, cv::Mat> images;
};

class SnapshotReader {
 public:
  explicit SnapshotReader(std::filesystem::path record_dir);
  ~SnapshotReader();
  // Everything up to `at_frame` (record mode's slider), or the latest. Throws Error for a
  // record that cannot be read; a frame whose image or mesh is unreadable is left empty.
  // `decode_tiles` false: tiles not decoded yet show the camera's previous image and
  // tiles_pending is set (decoding four full images takes ~50-100 ms; a new measurement
  // should not wait for it).
  // `health`: the live cameras' state (empty: from the record). `images`: the latest shot's
  // images already in memory (camera id -> image), used instead of decoding its PNGs.
  Snapshot Read(std::optional<int> at_frame = std::nullopt, const LiveHealth& health = {},
                bool decode_tiles = true, const ShotImages& images = {});

 private:
  struct Cache;
  void ReadView(const TestRecord& record, Database& db, int limit, Snapshot& s);
  void ReadField(const TestRecord& record, Database& db, int frame);
  std::filesystem::path dir_;
  std::unique_ptr<Cache> cache_;
};

}  // namespace tubescope::console
