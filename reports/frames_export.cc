#include "reports/frames_export.h"

#include <fmt/core.h>

#include "core/util/atomic_file.h"

namespace tubescope {
namespace {

std::string Cell(const std::optional<double>& v, int digits = 4) {
  return v ? fmt::format("{:.{}f}", *v, digits) : "";
}
std::string HeightName(double h) { return fmt::format("{:g}", h); }

std::string BulgeCells(const FrameRecordRow& row, const CycleTable& t) {
  if (!row.bulge || !row.bulge->bulge.ok) return ",,,,,,";
  if (t.bulge.band.baseline_frames == 0) {
    const LocalBulge& b = row.bulge->bulge;
    return fmt::format(",{:.4f},{:.1f},{:.1f},,,", b.amplitude_mm, b.height_mm, b.angle_deg);
  }
  const LocalBulge& b = row.bulge->bulge;
  return fmt::format(",{:.4f},{:.1f},{:.1f},{:.4f},{},{}", b.amplitude_mm, b.height_mm,
                     b.angle_deg, t.bulge.band.Upper(b), t.bulge.band.Beyond(b) ? 1 : 0,
                     t.onset == &row ? 1 : 0);
}

}  // namespace

std::string FramesCsv(const CycleTable& t) {
  std::string out =
      "frame,timestamp_s,load_kN,displacement_mm,drift_ratio,cycle,half_cycle,peak,"
      "bulge_amplitude_mm,bulge_height_mm,bulge_angle_deg,bulge_band_mm,bulge_beyond_band,"
      "bulge_onset";
  for (double h : t.heights) out += fmt::format(",diameter_{}_mm", HeightName(h));
  for (const std::string& p : t.pairs) out += fmt::format(",stagger_{0}_px_mm,stagger_{0}_pz_mm", p);
  out += '\n';
  for (const FrameRecordRow& row : t.frames) {
    out += fmt::format("{},{:.3f}", row.frame, row.timestamp_s);
    if (const auto& l = row.load) {
      out += fmt::format(",{},{:.4f},{},{},{},{}", Cell(l->load_kN), l->displacement_mm,
                         l->drift_ratio != 0. || l->displacement_mm == 0.
                             ? fmt::format("{:.6f}", l->drift_ratio)
                             : "",
                         l->cycle, l->half, l->peak ? 1 : 0);
    } else {
      out += ",,,,,,";
    }
    out += BulgeCells(row, t);
    for (double h : t.heights) {
      const auto d = row.diameter_mm.find(h);
      out += "," + (d == row.diameter_mm.end() ? std::string() : fmt::format("{:.4f}", d->second));
    }
    for (const std::string& p : t.pairs) {
      const Stagger* s = nullptr;
      for (const Stagger& x : row.staggers) s = x.pair == p ? &x : s;
      out += s ? fmt::format(",{:.4f},{:.4f}", s->px_mm, s->pz_mm) : ",,";
    }
    out += '\n';
  }
  return out;
}

std::string CyclesCsv(const CycleTable& t) {
  std::string out =
      "cycle,first_frame,last_frame,frames,push_peak_mm,pull_peak_mm,max_load_kN,min_load_kN,"
      "bulge_max_mm,onset";
  for (double h : t.heights) {
    out += fmt::format(",peak_change_{0}_mm,residual_{0}_mm", HeightName(h));
  }
  out += '\n';
  for (const CycleRow& c : t.cycles) {
    out += fmt::format("{},{},{},{},{:.4f},{:.4f},{},{},{},{}", c.cycle, c.first_frame,
                       c.last_frame, c.frames, c.push_peak_mm, c.pull_peak_mm,
                       Cell(c.max_load_kN), Cell(c.min_load_kN), Cell(c.bulge_max_mm),
                       c.onset ? 1 : 0);
    for (double h : t.heights) {
      const auto p = c.peak_change_mm.find(h);
      const auto r = c.residual_mm.find(h);
      out += fmt::format(",{},{}", p == c.peak_change_mm.end() ? "" : Cell(p->second),
                         r == c.residual_mm.end() ? "" : Cell(r->second));
    }
    out += '\n';
  }
  return out;
}

int WriteCsvFile(const std::string& csv, const std::filesystem::path& file) {
  WriteTextAtomically(file, csv);
  int rows = -1;
  for (char c : csv) rows += c == '\n';
  return rows;
}

}  // namespace tubescope
