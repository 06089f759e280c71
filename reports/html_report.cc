#include "reports/html_report.h"

#include "analysis/results/result_store.h"
#include "calibration/calibration_store.h"
#include "core/database/run_store.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include <fmt/core.h>

#include "analysis/monitoring/metrics.h"
#include "analysis/surface/specimen_frame.h"
#include "analysis/surface/surface_mesh.h"
#include "core/database/event_store.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/html.h"
#include "core/util/version.h"
#include "reports/chart.h"
#include "reports/csv_export.h"
#include "reports/cycles_section.h"
#include "reports/deformation_render.h"
#include "reports/frame_sequence.h"
#include "reports/gauge_section.h"
#include "reports/radial_map_render.h"
#include "reports/report_summary.h"
#include "reports/stagger_methods_section.h"
#include "reports/store_series.h"
#include "reports/strain_section.h"

namespace tubescope {
namespace fs = std::filesystem;
namespace {

std::string Img(const std::string& file, const std::string& alt) {
  return fmt::format("<img src=\"{}\" alt=\"{}\">\n", file, HtmlEscape(alt));
}

double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0.;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Per section and estimator, the median sigma of the corrected diameters and of each
// part of its budget over the frames, and which part dominates in how many frames (empty when
// no diameter has a sigma).
std::string BudgetTable(const std::vector<Measurement>& measurements) {
  struct Parts {
    std::vector<double> total, calibration, matching, stagger, fit;
    std::map<std::string, int> dominant;
  };
  std::map<std::pair<double, Estimator>, Parts> sections;
  for (const Measurement& m : measurements) {
    if (m.method != Method::kCorrected || !m.sigma) continue;
    Parts& p = sections[{m.height_mm, m.estimator}];
    const SigmaBudget& b = *m.sigma;
    p.total.push_back(b.Total());
    p.calibration.push_back(b.calibration_mm), p.matching.push_back(b.matching_mm);
    p.stagger.push_back(b.stagger_mm), p.fit.push_back(b.fit_mm);
    ++p.dominant[b.Dominant()];
  }
  if (sections.empty()) return "";
  std::string h =
      "<h2>Uncertainty budget</h2><p>Each corrected diameter's sigma and its parts, the median "
      "over the frames (mm), and the part that dominates in how many frames "
      "(docs/uncertainty.md).</p>\n<table><tr><th>height mm</th><th>estimator</th>"
      "<th>frames</th><th>sigma</th><th>calibration</th><th>matching</th><th>stagger</th>"
      "<th>fit</th><th class=l>dominant part</th></tr>\n";
  for (const auto& [key, p] : sections) {
    std::vector<std::pair<int, std::string>> by_count;
    for (const auto& [part, n] : p.dominant) by_count.emplace_back(-n, part);
    std::sort(by_count.begin(), by_count.end());
    std::string dominant;
    for (const auto& [n, part] : by_count)
      dominant += fmt::format("{}{} ({})", dominant.empty() ? "" : ", ", part, -n);
    h += fmt::format(
        "<tr><td>{:g}</td><td class=l>{}</td><td>{}</td><td>{:.3f}</td><td>{:.3f}</td>"
        "<td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td><td class=l>{}</td></tr>\n",
        key.first, ToString(key.second), p.total.size(), MedianOf(p.total), MedianOf(p.calibration),
        MedianOf(p.matching), MedianOf(p.stagger), MedianOf(p.fit), dominant);
  }
  return h + "</table>\n";
}

// The corrected diameters whose sigma rests on weak geometry (measurements.flag), at most
// kShown of them with the count (empty when none is flagged).
std::string WeakGeometryTable(const std::vector<Measurement>& measurements) {
  constexpr std::size_t kShown = 40;
  std::vector<const Measurement*> flagged;
  for (const Measurement& m : measurements) {
    if (m.method == Method::kCorrected && !m.flag.empty()) flagged.push_back(&m);
  }
  if (flagged.empty()) return "";
  std::string h = fmt::format(
      "<h2>Weak geometry</h2><p>{} corrected diameter(s) rest on weak geometry: a laser-line "
      "crossing of the mesh seen by too few points, so its sigma was taken from a wider window "
      "or could not be estimated (docs/uncertainty.md). Read these values with their sigma.{}"
      "</p>\n<table><tr><th>frame</th><th>height mm</th><th>estimator</th><th>diameter mm</th>"
      "<th>sigma mm</th><th class=l>why</th></tr>\n",
      flagged.size(),
      flagged.size() > kShown ? fmt::format(" The first {} are listed.", kShown) : "");
  for (std::size_t i = 0; i < flagged.size() && i < kShown; ++i) {
    const Measurement& m = *flagged[i];
    h += fmt::format(
        "<tr><td>{}</td><td>{:g}</td><td class=l>{}</td><td>{:.3f}</td><td>{}</td>"
        "<td class=l>{}</td></tr>\n",
        m.frame, m.height_mm, ToString(m.estimator), m.diameter_mm,
        m.sigma ? fmt::format("{:.3f}", m.sigma->Total()) : "", HtmlEscape(m.flag));
  }
  return h + "</table>\n";
}

}  // namespace

void ReportOptions::Check() const {
  for (int f : frames) options::ExpectNonNegative("frames", f);
}

namespace {

bool AnyPoints(const std::vector<ChartSeries>& series) {
  for (const auto& x : series) {
    if (!x.x.empty()) return true;
  }
  return false;
}

// What the report's sections share: the record, its frames and laser readings, where the
// images go, and the tally of what was written.
struct ReportContext {
  const TestRecord& record;
  Database& db;
  const ReportOptions& o;
  fs::path dir;
  ReportResult& result;
  std::vector<FrameRow> frames;
  std::vector<int> done;  // done frames, in frame order
  std::vector<FrameTime> times;
  std::map<int, double> time_of;
  std::vector<LaserReading> laser;

  // Writes `img` to `name` (PNG) in the report's folder; returns the name.
  std::string Save(const std::string& name, const cv::Mat& img) {
    WritePng(dir / name, img);
    ++result.images;
    return name;
  }
  // A chart as PNG (shown) and SVG (linked); returns its HTML.
  std::string Chart(const std::string& stem, const std::vector<ChartSeries>& series,
                    const ChartOptions& co) {
    const std::string svg = o.svg ? stem + ".svg" : "";
    const cv::Mat img = RenderChart(series, co, o.svg ? dir / svg : fs::path());
    if (o.svg) ++result.images;
    std::string html = Img(Save(stem + ".png", img), co.title);
    if (o.svg)
      html +=
          fmt::format("<p class=svg><a href=\"{}\">{} (SVG)</a></p>\n", svg, HtmlEscape(co.title));
    return html;
  }
  ChartWriter Writer() {
    return [this](const std::string& stem, const std::vector<ChartSeries>& series,
                  const ChartOptions& co) { return Chart(stem, series, co); };
  }
};

// The page's head and title.
std::string HeadSection(ReportContext& c) {
  std::string h =
      R"(<!DOCTYPE html><html><head><meta charset="utf-8"><title>TubeScope report</title>
<style>body{font-family:sans-serif;margin:2em;max-width:1400px}table{border-collapse:collapse;margin:1em 0}
td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}th{background:#f4f4f4}td.l{text-align:left}
img{max-width:100%;margin:4px 0}.half img{max-width:49%}tr.alarm td{background:#fde2e2}
th.l{text-align:left}code{word-break:break-all}
.summary{background:#eef4fb;border:1px solid #9bbbe0;padding:0 1em;margin:1em 0}
.summary table{margin:0.5em 0 1em}#contents{margin:1em 0;line-height:1.6}</style></head><body>
)";
  h += fmt::format("<h1>TubeScope report: {}</h1>\n<p>Record {}<br>TubeScope {}</p>\n",
                   HtmlEscape(c.record.root().filename().string()),
                   HtmlEscape(c.record.root().string()), HtmlEscape(SoftwareVersion()));
  return h;
}

// The rig and the calibration.
std::string RigSection(ReportContext& c) {
  const Rig& rig = c.record.rig();
  std::string h = fmt::format(
      "<h2>Rig</h2><p>{} cameras in {} stereo pairs; specimen nominal diameter {:g} mm; "
      "sections at",
      rig.cameras.size(), rig.pairs.size(), rig.specimen.nominal_diameter_mm);
  for (double s : rig.specimen.sections_mm) h += fmt::format(" {:g}", s);
  h += " mm.</p>\n";
  if (const auto cal = CalibrationStore(c.db).LatestCalibration()) {
    h += fmt::format(
        "<p>Calibration {} ({}): verdict <b>{}</b>; details in "
        "<code>results/calibration/report.html</code>.</p>\n",
        cal->id, HtmlEscape(cal->created_utc), ToString(cal->verdict));
  } else {
    h += "<p>No calibration in the database.</p>\n";
  }
  return h;
}

// The frames' counts, the done frames whose later attempt failed, the failed frames.
std::string FramesSection(ReportContext& c) {
  const FrameCounts counts = RunStore(c.db).CountFrames();
  std::string h = fmt::format("<h2>Frames</h2><p>{} done, {} failed, {} pending.</p>\n",
                              counts.done, counts.failed, counts.pending);
  bool any_retry = false;
  for (const FrameRow& f : c.frames) {
    if (f.retry_failure.empty()) continue;
    if (!any_retry) {
      h += "<p>Done frames whose later attempt failed (their earlier result is kept and shown):"
           "</p><table><tr><th>frame</th><th class=l>why the later attempt failed</th></tr>\n";
    }
    any_retry = true;
    h += fmt::format("<tr><td>{}</td><td class=l>{}</td></tr>\n", f.frame,
                     HtmlEscape(f.retry_failure));
  }
  if (any_retry) h += "</table>\n";
  bool any_failed = false;
  for (const FrameRow& f : c.frames) {
    if (f.status != FrameStatus::kFailed) continue;
    if (!any_failed) h += "<table><tr><th>failed frame</th><th class=l>reason</th></tr>\n";
    any_failed = true;
    h += fmt::format("<tr><td>{}</td><td class=l>{}</td></tr>\n", f.frame, HtmlEscape(f.reason));
  }
  if (any_failed) h += "</table>\n";
  return h;
}

// The metrics against the laser: a table per section and pooled, a chart per metric.
std::string MetricsSection(ReportContext& c, const std::vector<Measurement>& measurements) {
  std::string h = "<h2>Diameters against the laser</h2>\n";
  if (c.laser.empty()) return h + "<p>No reference/laser.csv.</p>\n";
  h += "<table><tr><th>height mm</th><th>method</th><th>estimator</th><th>frames</th>"
       "<th>M mm</th><th>MAE mm</th><th>MRE %</th><th>RMSE mm</th></tr>\n";
  auto rows = CompareWithReference(measurements, c.times, c.laser);
  for (const auto& m : PoolMetrics(measurements, c.times, c.laser)) rows.push_back(m);
  for (const SectionMetrics& m : rows) {
    h += fmt::format(
        "<tr><td>{}</td><td class=l>{}</td><td class=l>{}</td><td>{}</td><td>{:.3f}</td>"
        "<td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td></tr>\n",
        std::isnan(m.height_mm) ? std::string("all") : fmt::format("{:g}", m.height_mm),
        ToString(m.method), ToString(m.estimator), m.matched, m.max_abs_mm, m.mae_mm, m.mre_percent,
        m.rmse_mm);
  }
  h += "</table>\n";
  // One chart: the mean absolute error per section (the table has the other metrics).
  const MetricChart mc = MetricSeries(rows, Metric::kMae);
  if (!AnyPoints(mc.series)) return h;
  const std::string name = ToString(Metric::kMae);
  return h + c.Chart("metric_MAE", mc.series,
                     {name + " per section", "section", name, 700, 400, mc.categories});
}

// Each section's diameter over time (with the laser where it has one).
std::string DiameterCharts(ReportContext& c) {
  std::string h;
  for (double s : c.record.rig().specimen.sections_mm) {
    ChartOptions co;
    co.title = fmt::format("diameter at {:g} mm", s);
    co.x_title = "time (s)";
    co.y_title = "diameter (mm)";
    const auto series = DiameterSeries(c.db, c.laser, s);
    if (!AnyPoints(series)) continue;
    h += c.Chart(fmt::format("diameter_{:g}", s), series, co);
  }
  return h;
}

// One px and one pz curve per moved pair (named when the rig moves more than one).
std::string StaggerSection(ReportContext& c) {
  const ResultStore results(c.db);
  std::map<std::string, std::pair<ChartSeries, ChartSeries>> by_pair;
  for (int f : c.done) {
    for (const Stagger& st : results.FrameStagger(f)) {
      auto& [px, pz] = by_pair[st.pair];
      px.x.push_back(c.time_of[f]);
      px.y.push_back(st.px_mm);
      pz.x.push_back(c.time_of[f]);
      pz.y.push_back(st.pz_mm);
    }
  }
  if (by_pair.empty()) return "";
  std::vector<ChartSeries> curves;
  for (auto& [pair, xz] : by_pair) {
    const std::string suffix = by_pair.size() > 1 ? " " + pair : "";
    xz.first.name = "px" + suffix + " (mm)";
    xz.first.rgb[0] = 200, xz.first.rgb[1] = 40, xz.first.rgb[2] = 40;
    xz.second.name = "pz" + suffix + " (mm)";
    xz.second.rgb[0] = 40, xz.second.rgb[1] = 40, xz.second.rgb[2] = 200;
    curves.push_back(xz.first);
    curves.push_back(xz.second);
  }
  return "<h2>Stagger correction</h2>\n" +
         c.Chart("stagger", curves, {"stagger correction P_M", "time (s)", "shift (mm)", 900, 400});
}

// The meshes the deformation section shows in detail (options.frames, else the first and the
// last), each with its bulge peak, and every readable mesh's peak as a curve over time.
struct DeformationFrames {
  ChartSeries bulge{"bulge peak (mm)", {}, {}, {180, 20, 40}, ChartStyle::kLine};
  std::map<int, std::pair<TriangleMesh, BulgePeak>> shown;
  std::string unreadable;  // HTML: the frames whose mesh could not be read
};

DeformationFrames LoadDeformationFrames(ReportContext& c, const FrameMeshes& meshes) {
  DeformationFrames d;
  std::vector<int> detail = c.o.frames;
  if (detail.empty() && !meshes.empty()) {
    detail = {meshes.frames().front().frame, meshes.frames().back().frame};
  }
  for (std::size_t i = 0; i < meshes.frames().size(); ++i) {
    const int f = meshes.frames()[i].frame;
    TriangleMesh mesh;
    try {
      mesh = meshes.Load(i);
    } catch (const std::exception& e) {
      d.unreadable +=
          fmt::format("<p>Frame {}: mesh not readable: {}</p>\n", f, HtmlEscape(e.what()));
      continue;
    }
    RadialMapOptions ro;
    ro.min_height_mm = 20.;
    const BulgePeak peak = FindBulgePeak(UnwrapMesh(mesh, ro));
    if (peak.ok) {
      d.bulge.x.push_back(c.time_of[f]);
      d.bulge.y.push_back(peak.amplitude_mm);
    }
    if (std::find(detail.begin(), detail.end(), f) != detail.end()) {
      d.shown[f] = {std::move(mesh), peak};
    }
  }
  return d;
}

// One shown frame: its bulge peak, deformation sheet and radial map at the common `range`.
std::string DeformationFrame(ReportContext& c, int f, const TriangleMesh& mesh,
                             const BulgePeak& peak, double range) {
  std::string h = fmt::format("<h3>Frame {} (t = {:g} s)</h3>\n", f, c.time_of[f]);
  if (peak.significant) {
    h += fmt::format("<p>Bulge peak {:+.2f} mm at {:.0f} mm, {:.0f}&deg;.</p>\n", peak.amplitude_mm,
                     peak.height_mm, peak.angle_deg);
  } else if (peak.ok) {
    h += fmt::format(
        "<p>No bulge: the largest outward deviation is {:+.2f} mm (below "
        "1 mm).</p>\n",
        peak.amplitude_mm);
  }
  DeformationRenderOptions dro;
  dro.width = dro.height = 360;
  dro.range_mm = range;
  dro.sections_mm = c.record.rig().specimen.sections_mm;
  dro.caption = fmt::format("frame {}  t = {:g} s", f, c.time_of[f]);
  h += Img(c.Save(fmt::format("deformation_{:06d}.png", f), RenderDeformationSheet(mesh, dro)),
           "deformation");
  RadialMapOptions ro;
  ro.min_height_mm = 20.;
  h += Img(c.Save(fmt::format("radial_map_{:06d}.png", f),
                  RenderRadialMap(UnwrapMesh(mesh, ro), range, peak)),
           "radial map");
  return h;
}

// The deformation (every done frame's mesh against the reference: the first frame's cylinder
// or the nominal diameter): the bulge curve and the shown frames; `range` gets the colour
// range (mm) the frames share.
std::string DeformationSection(ReportContext& c, const DeformationFrames& d, double* range) {
  *range = 1.;
  for (const auto& [f, mp] : d.shown) *range = std::max(*range, std::abs(mp.second.amplitude_mm));
  if (d.shown.empty()) return "";
  const std::string reference_name = c.o.reference == DeviationReference::kNominal
                                         ? "the nominal diameter"
                                         : "the first frame's cylinder";
  std::string h = "<h2>Deformation (radial deviation from " + reference_name + ")</h2>\n";
  if (!d.bulge.x.empty()) {
    h += c.Chart("bulge", {d.bulge},
                 {"bulge amplitude", "time (s)", "peak radial deviation (mm)", 900, 400});
  }
  for (const auto& [f, mp] : d.shown) h += DeformationFrame(c, f, mp.first, mp.second, *range);
  return h;
}

// Every frame as PNG, with the GIF and MP4 where ffmpeg made them.
std::string SequenceSection(ReportContext& c, const FrameMeshes& meshes, double range,
                            const ProgressCallback& progress) {
  SequenceOptions so;
  so.range_mm = range;
  so.sections_mm = c.record.rig().specimen.sections_mm;
  const SequenceResult seq = RenderSequence(meshes, so, c.dir / "sequence", progress);
  c.result.sequence_frames = static_cast<int>(seq.pngs.size());
  c.result.animation_note = seq.animation_note;
  std::string h = fmt::format("<h2>Sequence</h2><p>{} frames in <code>sequence/</code> ({}).</p>\n",
                              seq.pngs.size(), HtmlEscape(seq.animation_note));
  if (!seq.gif.empty()) {
    h += Img("sequence/" + seq.gif.filename().string(), "deformation over the test");
    h += "<p><a href=\"sequence/" + seq.mp4.filename().string() + "\">MP4</a></p>\n";
  }
  return h;
}

// The event log (alarms, failed frames, notes; core/database/event_store.h).
std::string EventsSection(ReportContext& c) {
  const std::vector<Event> events = EventStore(c.db).Events();
  if (events.empty()) return "";
  std::string h = fmt::format("<h2>Event log</h2><p>{} events.</p>", events.size());
  h += "<table><tr><th class=l>UTC</th><th class=l>kind</th><th>frame</th><th>pair</th>"
       "<th class=l>what</th></tr>\n";
  for (const Event& e : events) {
    h += fmt::format(
        "<tr{}><td class=l>{}</td><td class=l>{}</td><td>{}</td><td>{}</td><td class=l>{}</td>"
        "</tr>\n",
        e.kind == EventKind::kAlarm ? " class=alarm" : "", HtmlEscape(e.utc), ToString(e.kind),
        e.frame ? std::to_string(*e.frame) : "", HtmlEscape(e.pair), HtmlEscape(e.message));
  }
  return h + "</table>\n";
}

// The measurement report's tables, or why they could not be made.
std::string MeasurementSection(const TestRecord& record, Database& db,
                               const MeasurementReportInputs& in) {
  try {
    return ToHtml(BuildMeasurementReport(record, db, in));
  } catch (const Error& e) {
    return "<h2>Measurement report</h2>\n<p>Not made: " + HtmlEscape(e.what()) + "</p>\n";
  }
}

// Provenance: every run with its command, status, version and complete options.
std::string RunsSection(ReportContext& c) {
  std::string h =
      "<h2>Runs</h2><table><tr><th>run</th><th class=l>command</th><th class=l>started</th>"
      "<th class=l>status</th><th class=l>version</th><th class=l>options</th></tr>\n";
  for (const RunRow& r : RunStore(c.db).Runs()) {
    h += fmt::format(
        "<tr><td>{}</td><td class=l>{}</td><td class=l>{}</td><td class=l>{}</td>"
        "<td class=l>{}</td><td class=l><code>{}</code></td></tr>\n",
        r.id, HtmlEscape(r.info.command), HtmlEscape(r.started_utc), ToString(r.status),
        HtmlEscape(r.info.software_version), HtmlEscape(r.info.options_json));
  }
  return h + "</table>\n";
}

// Each section's corrected diameter change, first to last done frame (the mesh's, else the
// fit's), with its sigma where both frames have one.
std::vector<ReportSummary::Section> DiameterChanges(const std::vector<Measurement>& measurements) {
  std::map<double, std::map<int, const Measurement*>> by_height;  // height -> frame -> reported
  for (const auto& [frame, heights] : ReportedMeasurements(measurements)) {
    for (const auto& [h, m] : heights) by_height[h][frame] = m;
  }
  std::vector<ReportSummary::Section> out;
  for (const auto& [height, frames] : by_height) {
    const Measurement& a = *frames.begin()->second;
    const Measurement& b = *frames.rbegin()->second;
    ReportSummary::Section s{height, a.frame, b.frame, b.diameter_mm - a.diameter_mm, {}};
    if (a.sigma && b.sigma) s.sigma_mm = std::hypot(a.sigma->Total(), b.sigma->Total());
    out.push_back(s);
  }
  return out;
}

ReportSummary Summarize(ReportContext& c, const std::vector<Measurement>& measurements,
                        const CycleTable& cycles) {
  ReportSummary s;
  for (const FrameRow& f : c.frames) {
    if (f.status == FrameStatus::kDone) {
      ++s.done;
      if (!s.first_s || f.timestamp_s < *s.first_s) s.first_s = f.timestamp_s;
      if (!s.last_s || f.timestamp_s > *s.last_s) s.last_s = f.timestamp_s;
    } else if (f.status == FrameStatus::kFailed) {
      ++s.failed;
      s.failed_frames.push_back(f.frame);
    } else {
      ++s.pending;
    }
  }
  s.sections = DiameterChanges(measurements);
  for (const FrameBulge& b : cycles.bulge.frames) {
    if (!b.bulge.ok || b.bulge.is_reference) continue;
    if (!s.largest_bulge || b.bulge.amplitude_mm > s.largest_bulge->amplitude_mm) {
      s.largest_bulge =
          ReportSummary::Bulge{b.frame, b.bulge.amplitude_mm, b.bulge.height_mm, b.bulge.angle_deg};
    }
  }
  if (cycles.bulge.onset) s.onset_frame = cycles.bulge.onset->frame;
  s.loading_history = std::any_of(cycles.frames.begin(), cycles.frames.end(),
                                  [](const FrameRecordRow& f) { return f.load.has_value(); });
  s.cycles = static_cast<int>(cycles.cycles.size());
  for (const Event& e : EventStore(c.db).Events()) s.alarms += e.kind == EventKind::kAlarm;
  if (const auto cal = CalibrationStore(c.db).LatestCalibration()) {
    s.calibration = ToString(cal->verdict);
  }
  return s;
}

// The frames, their times and the laser readings, for every section.
void LoadReportInputs(ReportContext& c) {
  const auto laser = c.record.LaserReadings();
  if (laser) c.laser = *laser;
  c.frames = RunStore(c.db).Frames();
  for (const FrameRow& f : c.frames) {
    c.times.push_back({f.frame, f.timestamp_s});
    if (f.status == FrameStatus::kDone) c.done.push_back(f.frame);
  }
  c.result.frames_done = static_cast<int>(c.done.size());
  for (const FrameRow& f : c.frames) c.time_of[f.frame] = f.timestamp_s;
}

}  // namespace

ReportResult WriteReport(const TestRecord& record, Database& db, const ReportOptions& o,
                         const ProgressCallback& progress) {
  o.Check();
  ReportResult result;
  const fs::path dir = o.out_dir.empty() ? record.ResultPath("report") : o.out_dir;
  fs::create_directories(dir);
  ReportContext c{record, db, o, dir, result};
  LoadReportInputs(c);
  const auto measurements = ResultStore(db).Measurements();
  const CycleTable cycles = BuildCycleTable(record, db, ComputeBulgeHistory(record, db));
  std::string h = RigSection(c) + FramesSection(c) + MetricsSection(c, measurements);
  h += DiameterCharts(c);
  h += BudgetTable(measurements);
  h += WeakGeometryTable(measurements);
  Report(progress, {"report", 1, 4, "charts"});
  h += StaggerSection(c);
  h += StaggerMethodsSection(ResultStore(db).StaggerEstimates(), c.time_of, c.Writer());
  const FrameMeshes meshes(record, db, o.reference);
  const DeformationFrames deformation = LoadDeformationFrames(c, meshes);
  h += deformation.unreadable;
  Report(progress, {"report", 2, 4, "meshes"});
  double range = 1.;
  h += DeformationSection(c, deformation, &range);
  if (o.sequence && !meshes.empty()) h += SequenceSection(c, meshes, range, progress);
  h += CyclesSection(cycles, c.Writer());
  h += StrainSection(record, db, cycles, o.frames, c.Writer(),
                     [&c](const std::string& stem, const cv::Mat& img, const std::string& title) {
                       return Img(c.Save(stem + ".png", img), title);
                     });
  h += GaugeSection(record, db, cycles, c.Writer(),
                    o.measurement ? o.measurement->stationary : std::nullopt);
  if (o.measurement) h += MeasurementSection(record, db, *o.measurement);
  const auto timing = TimingSeries(db);
  if (AnyPoints(timing)) {
    h += "<h2>Processing time</h2>\n";
    h += c.Chart("processing_time", timing,
                 {"processing time per frame", "frame", "seconds", 900, 400});
  }
  Report(progress, {"report", 3, 4, "renderings"});
  h += EventsSection(c) + RunsSection(c);
  const std::string contents = TableOfContents(h);
  h = HeadSection(c) + SummaryHtml(Summarize(c, measurements, cycles)) + contents + h;
  h += "</body></html>\n";
  result.html = dir / "report.html";
  WriteTextAtomically(result.html, h);
  Report(progress, {"report", 4, 4, "html"});
  return result;
}

}  // namespace tubescope
