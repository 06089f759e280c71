#include "reports/cycle_table.h"

#include <algorithm>
#include <cmath>

#include "analysis/results/result_store.h"
#include "core/database/load_history_store.h"

namespace tubescope {
namespace {

// Height -> the corrected diameter a frame reports (ReportedMeasurements).
std::map<int, std::map<double, double>> ReportedDiameters(const ResultStore& results) {
  const std::vector<Measurement> measurements = results.Measurements();
  std::map<int, std::map<double, double>> out;
  for (const auto& [frame, by_height] : ReportedMeasurements(measurements)) {
    for (const auto& [h, m] : by_height) out[frame][h] = m->diameter_mm;
  }
  return out;
}

// The diameter change at the load's zero crossing between rows a and b (load of opposite signs).
std::optional<double> ChangeAtZeroLoad(const FrameRecordRow& a, const FrameRecordRow& b, double h,
                                       double d0) {
  if (!a.load || !b.load || !a.load->load_kN || !b.load->load_kN) return std::nullopt;
  const double la = *a.load->load_kN, lb = *b.load->load_kN;
  if (!(la * lb <= 0.) || la == lb) return std::nullopt;
  const auto da = a.diameter_mm.find(h), db = b.diameter_mm.find(h);
  if (da == a.diameter_mm.end() || db == b.diameter_mm.end()) return std::nullopt;
  const double w = la / (la - lb);
  return (1. - w) * da->second + w * db->second - d0;
}

void AddFrameToCycle(const FrameRecordRow& row, const CycleTable& t, CycleRow* c) {
  const FrameLoad& l = *row.load;
  if (c->frames == 0) c->first_frame = row.frame;
  c->last_frame = row.frame;
  ++c->frames;
  c->push_peak_mm = std::max(c->push_peak_mm, l.displacement_mm);
  c->pull_peak_mm = std::min(c->pull_peak_mm, l.displacement_mm);
  if (l.load_kN) {
    c->max_load_kN = std::max(c->max_load_kN.value_or(*l.load_kN), *l.load_kN);
    c->min_load_kN = std::min(c->min_load_kN.value_or(*l.load_kN), *l.load_kN);
  }
  for (const auto& [h, d] : row.diameter_mm) {
    const auto ref = t.reference_diameter_mm.find(h);
    if (ref == t.reference_diameter_mm.end()) continue;
    const double change = d - ref->second;
    auto it = c->peak_change_mm.find(h);
    if (it == c->peak_change_mm.end() || std::abs(change) > std::abs(it->second)) {
      c->peak_change_mm[h] = change;
    }
  }
  if (row.bulge && row.bulge->bulge.ok) {
    c->bulge_max_mm = std::max(c->bulge_max_mm.value_or(-1e30), row.bulge->bulge.amplitude_mm);
  }
  if (t.onset == &row) c->onset = true;
}

void BuildCycles(CycleTable* t) {
  std::map<int, CycleRow> cycles;
  const FrameRecordRow* previous = nullptr;
  for (const FrameRecordRow& row : t->frames) {
    if (!row.load) continue;
    CycleRow& c = cycles[row.load->cycle];
    c.cycle = row.load->cycle;
    AddFrameToCycle(row, *t, &c);
    // A zero crossing of the load from the previous frame: the residual of the cycle it ends
    // (the last crossing wins).
    if (previous) {
      CycleRow& ended = cycles[previous->load->cycle];
      for (double h : t->heights) {
        const auto ref = t->reference_diameter_mm.find(h);
        if (ref == t->reference_diameter_mm.end()) continue;
        if (auto r = ChangeAtZeroLoad(*previous, row, h, ref->second)) ended.residual_mm[h] = r;
      }
    }
    previous = &row;
  }
  for (auto& [n, c] : cycles) t->cycles.push_back(c);
}

}  // namespace

std::map<int, std::map<double, const Measurement*>> ReportedMeasurements(
    const std::vector<Measurement>& measurements) {
  std::map<int, std::map<double, const Measurement*>> out;
  for (const Measurement& m : measurements) {
    if (m.method != Method::kCorrected || !std::isfinite(m.height_mm)) continue;
    const Measurement*& slot = out[m.frame][m.height_mm];
    if (!slot || (m.estimator == Estimator::kMesh && slot->estimator != Estimator::kMesh)) {
      slot = &m;
    }
  }
  return out;
}

CycleTable BuildCycleTable(const TestRecord& record, Database& db, BulgeHistory bulge) {
  CycleTable t;
  t.bulge = std::move(bulge);
  std::vector<FrameTime> times;
  for (const FrameEntry& e : record.Frames()) times.push_back({e.frame, e.timestamp_s});
  const auto stored = LoadHistoryStore(db).Load();
  const double height = record.rig().specimen.height_mm.value_or(0.);
  const std::vector<FrameLoad> loads =
      stored ? JoinFrames(stored->history.samples, stored->offset_s, times, height)
             : std::vector<FrameLoad>{};
  const ResultStore results(db);
  const auto diameters = ReportedDiameters(results);
  std::set<double> heights;
  for (std::size_t i = 0; i < times.size(); ++i) {
    FrameRecordRow row;
    row.frame = times[i].frame;
    row.timestamp_s = times[i].timestamp_s;
    if (i < loads.size() && loads[i].in_log) row.load = loads[i];
    if (auto d = diameters.find(row.frame); d != diameters.end()) row.diameter_mm = d->second;
    for (const auto& [h, d] : row.diameter_mm) {
      heights.insert(h);
      if (!t.reference_diameter_mm.count(h)) t.reference_diameter_mm[h] = d;
    }
    row.bulge = t.bulge.Find(row.frame);
    row.staggers = results.FrameStagger(row.frame);
    for (const Stagger& s : row.staggers) t.pairs.insert(s.pair);
    t.frames.push_back(std::move(row));
  }
  t.heights.assign(heights.begin(), heights.end());
  // With a loading history the band's baseline is the first cycle (its measured frames after
  // the reference, where a cyclic protocol's small elastic cycles are), at least the default.
  int first_cycle_frames = 0;
  const int first_cycle = [&] {
    for (const FrameRecordRow& row : t.frames) {
      if (row.load) return row.load->cycle;
    }
    return -1;
  }();
  for (const FrameRecordRow& row : t.frames) {
    const bool measured = row.bulge && row.bulge->bulge.ok && !row.bulge->bulge.is_reference;
    if (measured && row.load && row.load->cycle == first_cycle) ++first_cycle_frames;
  }
  LocateOnset(&t.bulge, std::max(first_cycle_frames, DefaultBaselineFrames(t.bulge.frames.size())));
  if (t.bulge.onset) {
    const int onset_frame = t.bulge.onset->frame;
    for (const FrameRecordRow& row : t.frames) t.onset = row.frame == onset_frame ? &row : t.onset;
  }
  BuildCycles(&t);
  return t;
}

}  // namespace tubescope
