#include "app/console/snapshot.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>

#include <fmt/core.h>

#include "acquisition/live/shot_store.h"
#include "analysis/fields/virtual_instruments.h"
#include "analysis/monitoring/rig_drift.h"
#include "analysis/results/field_store.h"
#include "analysis/results/result_store.h"
#include "core/database/database.h"
#include "core/database/load_history_store.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "reports/frame_meshes.h"
#include "reports/store_series.h"

namespace tubescope::console {
namespace fs = std::filesystem;

constexpr int kTileWidth = 480;

namespace {
struct TileImage {
  int frame = -1;
  cv::Mat image;
  ImageFigures figures;
};
// camera id -> its newest decoded image.
using TileCache = std::map<std::string, TileImage>;
}  // namespace

struct SnapshotReader::Cache {
  std::optional<TestRecord> record;
  std::unique_ptr<Database> db;
  TileCache tiles;
  std::map<int, std::vector<Stagger>> stagger;  // per done frame
  int mesh_frame = -1;
  std::string cycle;  // the mesh frame's place in the loading history
  std::shared_ptr<const TriangleMesh> mesh;
  std::shared_ptr<const FrameField> field;
  cv::Mat map;
  BulgePeak peak;
  std::map<int, double> peaks;  // |peak amplitude| of the frames shown so far
  std::string field_key;        // the cached field's frame and stored row
  std::string instruments;      // rig.yaml's instruments read off `field`
};

SnapshotReader::SnapshotReader(fs::path record_dir)
    : dir_(std::move(record_dir)), cache_(std::make_unique<Cache>()) {}
SnapshotReader::~SnapshotReader() = default;

namespace {

void ReadTiles(const TestRecord& record, Database* db, int frame, const LiveHealth& health,
               bool decode, const ShotImages& in_memory, TileCache& cache, Snapshot& s) {
  std::vector<CameraStatsRow> stats;
  if (db) {
    const ShotStore shots(*db);
    for (const RunRow& run : RunStore(*db).Runs()) {  // the latest acquisition's statistics
      if (run.info.command != "acquire") continue;
      auto rows = shots.CameraStats(run.id);
      if (!rows.empty()) stats = std::move(rows);
    }
  }
  // The cameras' images in parallel (PNG decoding dominates).
  const auto& cameras = record.rig().cameras;
  std::vector<std::future<TileImage>> decoding(cameras.size());
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const auto it = cache.find(cameras[i].id);
    if (frame < 0 || (it != cache.end() && it->second.frame == frame)) continue;
    if (in_memory.frame == frame && in_memory.images.count(cameras[i].id)) {
      const cv::Mat& image = in_memory.images.at(cameras[i].id);  // no PNG to decode
      decoding[i] = std::async(std::launch::deferred, [&image, frame] {
        return TileImage{frame, SaturationOverlay(image, kTileWidth), MeasureImage(image)};
      });
      continue;
    }
    if (!decode) {
      s.tiles_pending = true;
      continue;
    }
    decoding[i] = std::async(std::launch::async, [&record, frame, id = cameras[i].id] {
      const cv::Mat image =
          cv::imread(record.frame_image(frame, id).string(), cv::IMREAD_UNCHANGED);
      return TileImage{frame, SaturationOverlay(image, kTileWidth), MeasureImage(image)};
    });
  }
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    if (decoding[i].valid()) cache[cameras[i].id] = decoding[i].get();
  }
  for (const Camera& c : cameras) {
    CameraTile t;
    t.id = c.id;
    t.serial = c.serial;
    if (const auto it = cache.find(c.id); it != cache.end()) {
      t.frame = it->second.frame;
      t.image = it->second.image;
      t.figures = it->second.figures;
    }
    for (const CameraStatsRow& r : stats) {
      if (r.camera != c.id) continue;
      t.shots = r.shots_ok;
      t.failures = r.failures;
      t.reconnects = r.reconnects;
      t.last_error = r.last_error;
    }
    if (health.count(c.id)) t.up = health.at(c.id);
    s.tiles.push_back(std::move(t));
  }
}

// "cycle 4 push +9.55 mm, 14.3 kN" from the stored loading history; empty without one.
std::string CycleText(const TestRecord& record, Database& db, int frame, double t_s) {
  const auto stored = LoadHistoryStore(db).Load();
  if (!stored) return "";
  const auto loads = JoinFrames(stored->history.samples, stored->offset_s, {{frame, t_s}},
                                record.rig().specimen.height_mm.value_or(0.));
  if (loads.empty() || !loads.front().in_log) return "";
  const FrameLoad& l = loads.front();
  return fmt::format("cycle {}{} {:+.2f} mm{}", l.cycle, l.half.empty() ? "" : " " + l.half,
                     l.displacement_mm, l.load_kN ? fmt::format(", {:.1f} kN", *l.load_kN) : "");
}

// The pairs' shifts over the measured frames, and the drift alarms standing at the end: the
// live path's rule (analysis/monitoring/rig_drift.h) replayed over the measured frames in frame
// order, so a record processed offline shows the same alarms as one watched live.
void ReadDrift(Database& db, const std::vector<std::pair<int, double>>& done, double alarm_mm,
               std::map<int, std::vector<Stagger>>& cache, Snapshot& s) {
  const ResultStore results(db);
  std::map<std::string, PairDrift> by_pair;
  DriftWatch watch(alarm_mm);
  std::vector<std::string> jumps;
  const int latest = done.empty() ? -1 : done.back().first;
  for (const auto& [frame, t] : done) {
    auto it = cache.find(frame);
    if (it == cache.end()) it = cache.emplace(frame, results.FrameStagger(frame)).first;
    for (const Stagger& st : it->second) {
      PairDrift& d = by_pair[st.pair];
      d.pair = st.pair;
      d.t_s.push_back(t);
      d.shift_mm.push_back(std::hypot(st.px_mm, st.pz_mm));
      d.px_mm = st.px_mm;
      d.pz_mm = st.pz_mm;
      for (const DriftAlarm& a : watch.Observe(frame, st.pair, {st.px_mm, st.pz_mm})) {
        if (a.message.find("jumped") != std::string::npos) {
          if (frame == latest) jumps.push_back(a.message);
        } else {
          d.alarm = a.raised;
          d.message = a.message;
        }
      }
    }
  }
  for (auto& [pair, d] : by_pair) {
    if (d.alarm) s.alarms.push_back(d.message);
    s.drift.push_back(std::move(d));
  }
  s.alarms.insert(s.alarms.end(), jumps.begin(), jumps.end());
}

}  // namespace

namespace {
double MsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

namespace {

// The done and failed frames up to `limit`, the events up to it (a bulge onset alarm stands in
// the banner, as the drift alarms do).
void ReadFramesAndEvents(Database& db, int limit, Snapshot& s) {
  for (const FrameRow& f : RunStore(db).Frames()) {
    if (f.frame > limit) continue;
    if (f.status == FrameStatus::kDone) {
      ++s.measured;
      s.done_frames.emplace_back(f.frame, f.timestamp_s);
    }
    s.failed += f.status == FrameStatus::kFailed;
  }
  for (Event& e : EventStore(db).Events()) {
    if (e.frame && *e.frame > limit) continue;
    if (e.kind == EventKind::kAlarm && e.message.rfind("bulge onset", 0) == 0) {
      s.alarms.push_back(e.message);
    }
    s.events.push_back(std::move(e));
  }
}

// Each section's diameter curves, cut at the slider's frame (`at_frame`) when there is one.
void ReadDiameters(const TestRecord& record, Database& db, std::optional<int> at_frame,
                   Snapshot& s) {
  const double until = s.done_frames.empty() ? 0. : s.done_frames.back().second;
  if (at_frame) s.cursor_time_s = until;
  const auto laser = record.LaserReadings().value_or(std::vector<LaserReading>{});
  for (double h : s.sections_mm) {
    SectionChart chart{h, DiameterSeries(db, laser, h)};
    for (ChartSeries& cs : chart.series) {  // as it was at the slider's frame
      std::size_t n = 0;
      while (n < cs.x.size() && (!at_frame || cs.x[n] <= until + 1e-9)) ++n;
      cs.x.resize(n);
      cs.y.resize(n);
      if (!cs.y_upper.empty()) cs.y_upper.resize(n);
    }
    s.diameters.push_back(std::move(chart));
  }
}

}  // namespace

// rig.yaml's instruments' readings in `field` as one line (a bad rig.yaml entry: its message).
std::string InstrumentsText(const TestRecord& record, const FrameField* field) {
  if (!field) return "";
  VirtualInstruments in;
  try {
    in = CollectInstruments(record.rig(), record.rig_path(), {}, {});
  } catch (const Error& e) {
    return e.what();
  }
  std::string out;
  for (const GaugeSpec& g : in.gauges) {
    const GaugeReading r = ReadGauge(g, *field);
    out += (out.empty() ? "" : "  ") +
           (r.strain ? fmt::format("{} {:.0f} ± {:.0f} µε", g.name, 1e6 * *r.strain, 1e6 * r.sigma)
                     : g.name + " no value");
  }
  for (const ExtensometerSpec& e : in.extensometers) {
    const ExtensometerReading r = ReadExtensometer(e, *field);
    out += (out.empty() ? "" : "  ") +
           (r.change_mm ? fmt::format("{} {:+.3f} ± {:.3f} mm", e.name, *r.change_mm, r.sigma_mm)
                        : e.name + " no value");
  }
  return out;
}

// The field of `frame` into the cache (read again when its stored row changed; none when it has
// no field or its file cannot be read).
void SnapshotReader::ReadField(const TestRecord& record, Database& db, int frame) {
  Cache& c = *cache_;
  const auto row = FieldStore(db).Frame(frame);
  const std::string key = row ? fmt::format("{} {} {}", frame, row->path, row->seconds) : "";
  if (key == c.field_key) return;
  c.field_key = key;
  c.field.reset();
  c.instruments.clear();
  if (!row) return;
  try {
    c.field = std::make_shared<const FrameField>(ReadFieldFile(record.ResultPath(row->path)));
    c.instruments = InstrumentsText(record, c.field.get());
  } catch (const std::exception& e) {
    log::Debug("console snapshot: frame {}'s field: {}", frame, e.what());
  }
}

// The latest mesh up to `limit` for the 3D view, its radial map and bulge peak (read again only
// when the shown frame changed; an unreadable mesh leaves the view empty).
void SnapshotReader::ReadView(const TestRecord& record, Database& db, int limit, Snapshot& s) {
  Cache& c = *cache_;
  const FrameMeshes meshes(record, db);
  std::optional<std::size_t> shown;
  for (std::size_t i = 0; i < meshes.frames().size(); ++i) {
    if (meshes.frames()[i].frame <= limit) shown = i;
  }
  if (!shown) return;
  const FrameMeshRef& ref = meshes.frames()[*shown];
  if (ref.frame != c.mesh_frame) {
    try {
      auto mesh = std::make_shared<TriangleMesh>(meshes.Load(*shown));
      RadialMapOptions ro;
      ro.min_height_mm = 20.;  // as the report: the foot's plate is not the tube
      const RadialMap map = UnwrapMesh(*mesh, ro);
      c.peak = FindBulgePeak(map);
      c.peaks[ref.frame] = std::abs(c.peak.amplitude_mm);
      double range = 1.;
      for (const auto& [f, a] : c.peaks) range = std::max(range, a);
      c.map = RenderRadialMap(map, range, c.peak);
      c.mesh = std::move(mesh);
      c.mesh_frame = ref.frame;
      c.cycle = CycleText(record, db, ref.frame, ref.timestamp_s);
    } catch (const std::exception&) {
      c.mesh.reset();
      c.field.reset();
      c.map = cv::Mat();
      c.mesh_frame = ref.frame;
    }
  }
  ReadField(record, db, ref.frame);
  s.view_frame = ref.frame;
  s.view_time_s = ref.timestamp_s;
  s.mesh = c.mesh;
  s.field = c.field;
  s.radial_map = c.map;
  s.peak = c.peak;
  s.cycle = c.cycle;
  s.instruments = c.field ? c.instruments : "";
  for (const auto& [f, a] : c.peaks) s.range_mm = std::max(s.range_mm, a);
}

Snapshot SnapshotReader::Read(std::optional<int> at_frame, const LiveHealth& health,
                              bool decode_tiles, const ShotImages& images) {
  const auto t0 = std::chrono::steady_clock::now();
  Cache& c = *cache_;
  if (!c.record) c.record = TestRecord::Open(dir_);
  const TestRecord& record = *c.record;
  Snapshot s;
  s.sections_mm = record.rig().specimen.sections_mm;
  const int limit = at_frame.value_or(std::numeric_limits<int>::max());
  for (const FrameEntry& e : record.Frames()) {
    if (e.frame > limit) break;
    ++s.shots;
    s.last_shot = e.frame;
  }
  if (!c.db && fs::exists(record.database_path())) c.db = Database::Open(record.database_path());
  ReadTiles(record, c.db.get(), s.last_shot, health, decode_tiles, images, c.tiles, s);
  const double tiles_ms = MsSince(t0);
  if (!c.db) return s;
  Database& db = *c.db;
  ReadFramesAndEvents(db, limit, s);
  ReadDiameters(record, db, at_frame, s);
  ReadDrift(db, s.done_frames, record.rig().drift.alarm_mm, c.stagger, s);
  const double series_ms = MsSince(t0) - tiles_ms;
  struct Timing {  // logged at debug level (tubescope -v console ...)
    double tiles, series;
    std::chrono::steady_clock::time_point t0;
    ~Timing() {
      log::Debug("console snapshot: tiles {:.1f} ms, series {:.1f} ms, mesh + map {:.1f} ms", tiles,
                 series, MsSince(t0) - tiles - series);
    }
  } timing{tiles_ms, series_ms, t0};
  if (!s.done_frames.empty()) ReadView(record, db, limit, s);
  return s;
}

}  // namespace tubescope::console
