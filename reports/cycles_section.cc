#include "reports/cycles_section.h"

#include <fmt/core.h>

#include "core/util/html.h"

namespace tubescope {
namespace {

constexpr unsigned char kBulgeRgb[3] = {180, 20, 40};
constexpr unsigned char kBandRgb[3] = {150, 150, 150};
constexpr unsigned char kOnsetRgb[3] = {0, 0, 0};

// Bulge amplitude and its noise band (BulgeBand::Upper) over the frames, the onset marked.
std::string BulgeOverFrames(const CycleTable& t, const ChartWriter& chart) {
  ChartSeries band{"noise band", {}, {}, {kBandRgb[0], kBandRgb[1], kBandRgb[2]}, ChartStyle::kBand};
  ChartSeries amp{"bulge amplitude (mm)", {}, {}, {kBulgeRgb[0], kBulgeRgb[1], kBulgeRgb[2]}};
  ChartSeries onset{"onset", {}, {}, {kOnsetRgb[0], kOnsetRgb[1], kOnsetRgb[2]}, ChartStyle::kMarkers};
  for (const FrameBulge& f : t.bulge.frames) {
    if (!f.bulge.ok) continue;
    if (t.bulge.band.baseline_frames > 0) {
      band.x.push_back(f.frame);
      band.y.push_back(0.);
      band.y_upper.push_back(t.bulge.band.Upper(f.bulge));
    }
    amp.x.push_back(f.frame);
    amp.y.push_back(f.bulge.amplitude_mm);
    if (t.onset && t.onset->frame == f.frame) {
      onset.x.push_back(f.frame);
      onset.y.push_back(f.bulge.amplitude_mm);
    }
  }
  if (amp.x.empty()) return "";
  std::vector<ChartSeries> series{amp};
  if (!band.x.empty()) series.insert(series.begin(), band);
  if (!onset.x.empty()) series.push_back(onset);
  return chart("bulge_local", series,
               {"bulge amplitude about the local axis", "frame", "largest outward deviation (mm)",
                900, 400});
}

using FrameValue = std::function<std::optional<double>(const FrameRecordRow&)>;

struct Curve {
  std::string name;
  FrameValue y;
};

// Curves against x through the frames in order (so a cyclic history draws its loops), the
// onset frame marked on the first curve.
std::string Loop(const CycleTable& t, const ChartWriter& chart, const std::string& stem,
                 const ChartOptions& co,
                 const FrameValue& x, const std::vector<Curve>& curves) {
  static const unsigned char palette[4][3] = {
      {30, 100, 220}, {230, 120, 20}, {20, 160, 60}, {120, 60, 170}};
  std::vector<ChartSeries> series;
  ChartSeries onset{"onset", {}, {}, {kOnsetRgb[0], kOnsetRgb[1], kOnsetRgb[2]}, ChartStyle::kMarkers};
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const unsigned char* c = palette[k % 4];
    ChartSeries s{curves[k].name, {}, {}, {c[0], c[1], c[2]}};
    for (const FrameRecordRow& row : t.frames) {
      const auto xv = x(row), yv = curves[k].y(row);
      if (!xv || !yv) continue;
      s.x.push_back(*xv);
      s.y.push_back(*yv);
      if (k == 0 && t.onset == &row) onset.x.push_back(*xv), onset.y.push_back(*yv);
    }
    if (!s.x.empty()) series.push_back(std::move(s));
  }
  if (series.empty()) return "";
  if (!onset.x.empty()) series.push_back(onset);
  return chart(stem, series, co);
}

std::string CycleTableHtml(const CycleTable& t) {
  std::string h =
      "<table><tr><th>cycle</th><th>frames</th><th>push peak mm</th><th>pull peak mm</th>"
      "<th>max load kN</th><th>min load kN</th><th>bulge max mm</th>";
  for (double s : t.heights) {
    h += fmt::format("<th>peak &Delta;D {0:g} mm</th><th>residual {0:g} mm</th>", s);
  }
  h += "</tr>\n";
  auto cell = [](const std::optional<double>& v) {
    return v ? fmt::format("{:.3f}", *v) : std::string();
  };
  for (const CycleRow& c : t.cycles) {
    h += fmt::format("<tr{}><td>{}{}</td><td>{}-{}</td><td>{:.2f}</td><td>{:.2f}</td><td>{}</td>"
                     "<td>{}</td><td>{}</td>",
                     c.onset ? " class=alarm" : "", c.cycle, c.onset ? " (onset)" : "",
                     c.first_frame, c.last_frame, c.push_peak_mm, c.pull_peak_mm,
                     cell(c.max_load_kN), cell(c.min_load_kN), cell(c.bulge_max_mm));
    for (double s : t.heights) {
      const auto p = c.peak_change_mm.find(s);
      const auto r = c.residual_mm.find(s);
      h += fmt::format("<td>{}</td><td>{}</td>",
                       p == c.peak_change_mm.end() ? "" : cell(p->second),
                       r == c.residual_mm.end() ? "" : cell(r->second));
    }
    h += "</tr>\n";
  }
  return h + "</table>\n";
}

}  // namespace

std::string CyclesSection(const CycleTable& t, const ChartWriter& chart) {
  if (t.bulge.frames.empty()) return "";
  std::string h = "<h2>Cycles and local buckling</h2>\n";
  if (const FrameRecordRow* o = t.onset) {
    const LocalBulge& b = o->bulge->bulge;
    h += fmt::format(
        "<p><b>Bulge onset</b> at frame {}{}: {:.2f} mm at {:.0f} mm, {:.0f}&deg;, beyond the "
        "noise band ({:.2f} mm there: the baseline {:.3f} mm of the first {} measured frames "
        "plus {:g} robust sigmas) on this and the next measured frame.</p>\n",
        o->frame, o->load ? fmt::format(", cycle {}", o->load->cycle) : "", b.amplitude_mm,
        b.height_mm, b.angle_deg, t.bulge.band.Upper(b), t.bulge.band.baseline_mm,
        t.bulge.band.baseline_frames, t.bulge.band.k);
  } else {
    h += t.bulge.band.baseline_frames == 0
             ? std::string("<p>Too few measured frames for the bulge's noise band (2 after the "
                           "first are needed).</p>\n")
             : fmt::format("<p>No bulge onset: no two measured frames in a row beyond the noise "
                           "band (the baseline {:.3f} mm of the first {} measured frames plus "
                           "{:g} robust sigmas).</p>\n",
                           t.bulge.band.baseline_mm, t.bulge.band.baseline_frames, t.bulge.band.k);
  }
  h += BulgeOverFrames(t, chart);
  if (t.cycles.empty()) {
    return h + "<p>No loading history imported: <code>tubescope load-history import</code> "
               "joins the controller's log to the frames for the hysteresis loops.</p>\n";
  }
  const FrameValue displacement = [](const FrameRecordRow& r) -> std::optional<double> {
    return r.load ? std::optional<double>(r.load->displacement_mm) : std::nullopt;
  };
  const FrameValue load = [](const FrameRecordRow& r) -> std::optional<double> {
    return r.load ? r.load->load_kN : std::nullopt;
  };
  std::vector<Curve> diameters;
  for (double s : t.heights) {
    const double d0 = t.reference_diameter_mm.at(s);
    diameters.push_back({fmt::format("{:g} mm", s),
                         [s, d0](const FrameRecordRow& r) -> std::optional<double> {
                           const auto d = r.diameter_mm.find(s);
                           if (d == r.diameter_mm.end()) return std::nullopt;
                           return d->second - d0;
                         }});
  }
  const std::vector<Curve> bulge{{"bulge amplitude", [](const FrameRecordRow& r) {
                                    return r.bulge && r.bulge->bulge.ok
                                               ? std::optional<double>(r.bulge->bulge.amplitude_mm)
                                               : std::nullopt;
                                  }}};
  h += "<p>Hysteresis: each section's diameter change from the first processed frame, and the "
       "bulge amplitude, through the frames in order; the onset marked.</p>\n<div class=half>\n";
  h += Loop(t, chart, "hysteresis_diameter_displacement",
            {"diameter change against displacement", "displacement (mm)", "diameter change (mm)", 700, 450},
            displacement, diameters);
  h += Loop(t, chart, "hysteresis_diameter_load",
            {"diameter change against load", "load (kN)", "diameter change (mm)", 700, 450}, load,
            diameters);
  h += Loop(t, chart, "hysteresis_bulge_displacement",
            {"bulge against displacement", "displacement (mm)", "bulge amplitude (mm)", 700, 450},
            displacement, bulge);
  h += Loop(t, chart, "hysteresis_bulge_load",
            {"bulge against load", "load (kN)", "bulge amplitude (mm)", 700, 450}, load, bulge);
  h += "</div>\n";
  return h + CycleTableHtml(t);
}

}  // namespace tubescope
