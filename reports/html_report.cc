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
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/database/event_store.h"
#include "core/util/html.h"
#include "core/util/version.h"
#include "reports/chart.h"
#include "reports/csv_export.h"
#include "reports/cycles_section.h"
#include "reports/stagger_methods_section.h"
#include "reports/deformation_render.h"
#include "reports/frame_sequence.h"
#include "reports/radial_map_render.h"
#include "reports/store_series.h"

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

// Issue 19: per section and estimator, the median sigma of the corrected diameters and of each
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
        key.first, ToString(key.second), p.total.size(), MedianOf(p.total),
        MedianOf(p.calibration), MedianOf(p.matching), MedianOf(p.stagger), MedianOf(p.fit),
        dominant);
  }
  return h + "</table>\n";
}

}  // namespace

void ReportOptions::Check() const {
  for (int f : frames) options::ExpectNonNegative("frames", f);
}

ReportResult WriteReport(const TestRecord& record, Database& db, const ReportOptions& o,
                         const ProgressCallback& progress) {
  o.Check();
  ReportResult result;
  const fs::path dir = o.out_dir.empty() ? record.ResultPath("report") : o.out_dir;
  fs::create_directories(dir);
  const Rig& rig = record.rig();
  const auto laser_opt = record.LaserReadings();
  const std::vector<LaserReading> laser = laser_opt ? *laser_opt : std::vector<LaserReading>{};
  const RunStore runs(db);
  const ResultStore results(db);
  std::vector<FrameRow> frames = runs.Frames();
  std::vector<int> done;
  std::vector<FrameTime> times;
  for (const FrameRow& f : frames) {
    times.push_back({f.frame, f.timestamp_s});
    if (f.status == FrameStatus::kDone) done.push_back(f.frame);
  }
  result.frames_done = static_cast<int>(done.size());
  std::map<int, double> time_of;
  for (const FrameRow& f : frames) time_of[f.frame] = f.timestamp_s;
  auto save = [&](const std::string& name, const cv::Mat& img) {
    WritePng(dir / name, img);
    ++result.images;
    return name;
  };
  // A chart as PNG (shown) and SVG (linked).
  auto chart = [&](const std::string& stem, const std::vector<ChartSeries>& series,
                   const ChartOptions& co) {
    const std::string svg = o.svg ? stem + ".svg" : "";
    const cv::Mat img = RenderChart(series, co, o.svg ? dir / svg : fs::path());
    if (o.svg) ++result.images;
    std::string html = Img(save(stem + ".png", img), co.title);
    if (o.svg)
      html +=
          fmt::format("<p class=svg><a href=\"{}\">{} (SVG)</a></p>\n", svg, HtmlEscape(co.title));
    return html;
  };
  auto any_points = [](const std::vector<ChartSeries>& series) {
    for (const auto& x : series) {
      if (!x.x.empty()) return true;
    }
    return false;
  };

  std::string h =
      R"(<!DOCTYPE html><html><head><meta charset="utf-8"><title>TubeScope report</title>
<style>body{font-family:sans-serif;margin:2em;max-width:1400px}table{border-collapse:collapse;margin:1em 0}
td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}th{background:#f4f4f4}td.l{text-align:left}
img{max-width:100%;margin:4px 0}.half img{max-width:49%}tr.alarm td{background:#fde2e2}</style></head><body>
)";
  h += fmt::format("<h1>TubeScope report: {}</h1>\n<p>Record {}<br>TubeScope {}</p>\n",
                   HtmlEscape(record.root().filename().string()),
                   HtmlEscape(record.root().string()), HtmlEscape(SoftwareVersion()));
  // Rig and calibration.
  h += fmt::format(
      "<h2>Rig</h2><p>{} cameras in {} stereo pairs; specimen nominal diameter {:g} mm; "
      "sections at",
      rig.cameras.size(), rig.pairs.size(), rig.specimen.nominal_diameter_mm);
  for (double s : rig.specimen.sections_mm) h += fmt::format(" {:g}", s);
  h += " mm.</p>\n";
  if (const auto cal = CalibrationStore(db).LatestCalibration()) {
    h += fmt::format(
        "<p>Calibration {} ({}): verdict <b>{}</b>; details in "
        "<code>results/calibration/report.html</code>.</p>\n",
        cal->id, HtmlEscape(cal->created_utc), ToString(cal->verdict));
  } else {
    h += "<p>No calibration in the database.</p>\n";
  }
  // Frames.
  const FrameCounts c = runs.CountFrames();
  h += fmt::format("<h2>Frames</h2><p>{} done, {} failed, {} pending.</p>\n", c.done, c.failed,
                   c.pending);
  bool any_retry = false;
  for (const FrameRow& f : frames) {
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
  for (const FrameRow& f : frames) {
    if (f.status != FrameStatus::kFailed) continue;
    if (!any_failed) h += "<table><tr><th>failed frame</th><th class=l>reason</th></tr>\n";
    any_failed = true;
    h += fmt::format("<tr><td>{}</td><td class=l>{}</td></tr>\n", f.frame, HtmlEscape(f.reason));
  }
  if (any_failed) h += "</table>\n";

  // Metrics.
  const auto measurements = results.Measurements();
  h += "<h2>Diameters against the laser</h2>\n";
  if (laser.empty()) {
    h += "<p>No reference/laser.csv.</p>\n";
  } else {
    h += "<table><tr><th>height mm</th><th>method</th><th>estimator</th><th>frames</th>"
         "<th>M mm</th><th>MAE mm</th><th>MRE %</th><th>RMSE mm</th></tr>\n";
    auto rows = CompareWithReference(measurements, times, laser);
    for (const auto& m : PoolMetrics(measurements, times, laser)) rows.push_back(m);
    for (const SectionMetrics& m : rows) {
      h += fmt::format(
          "<tr><td>{}</td><td class=l>{}</td><td class=l>{}</td><td>{}</td><td>{:.3f}</td>"
          "<td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td></tr>\n",
          std::isnan(m.height_mm) ? std::string("all") : fmt::format("{:g}", m.height_mm),
          ToString(m.method), ToString(m.estimator), m.matched, m.max_abs_mm, m.mae_mm,
          m.mre_percent, m.rmse_mm);
    }
    h += "</table>\n";
    h += "<div class=half>\n";
    for (Metric m : {Metric::kMaxAbs, Metric::kMae, Metric::kMre, Metric::kRmse}) {
      const MetricChart mc = MetricSeries(rows, m);
      if (!any_points(mc.series)) continue;
      const std::string name = ToString(m);
      const std::string stem = "metric_" + name.substr(0, name.find(' '));
      h +=
          chart(stem, mc.series, {name + " per section", "section", name, 700, 400, mc.categories});
    }
    h += "</div>\n";
  }
  for (double s : rig.specimen.sections_mm) {
    ChartOptions co;
    co.title = fmt::format("diameter at {:g} mm", s);
    co.x_title = "time (s)";
    co.y_title = "diameter (mm)";
    const auto series = DiameterSeries(db, laser, s);
    if (!any_points(series)) continue;
    h += chart(fmt::format("diameter_{:g}", s), series, co);
  }
  h += BudgetTable(measurements);
  Report(progress, {"report", 1, 4, "charts"});

  // Stagger.
  // One px and one pz curve per moved pair (named when the rig moves more than one).
  std::map<std::string, std::pair<ChartSeries, ChartSeries>> by_pair;
  for (int f : done) {
    for (const Stagger& st : results.FrameStagger(f)) {
      auto& [px, pz] = by_pair[st.pair];
      px.x.push_back(time_of[f]);
      px.y.push_back(st.px_mm);
      pz.x.push_back(time_of[f]);
      pz.y.push_back(st.pz_mm);
    }
  }
  if (!by_pair.empty()) {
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
    h += "<h2>Stagger correction</h2>\n";
    h += chart("stagger", curves, {"stagger correction P_M", "time (s)", "shift (mm)", 900, 400});
  }
  h += StaggerMethodsSection(ResultStore(db).StaggerEstimates(), time_of, chart);

  // Deformation: every done frame's mesh against the reference (first frame's cylinder or
  // the nominal diameter).
  const FrameMeshes meshes(record, db, o.reference);
  const std::string reference_name = o.reference == DeviationReference::kNominal
                                         ? "the nominal diameter"
                                         : "the first frame's cylinder";
  ChartSeries bulge{"bulge peak (mm)", {}, {}, {180, 20, 40}, ChartStyle::kLine};
  std::map<int, std::pair<TriangleMesh, BulgePeak>> shown;
  std::vector<int> detail = o.frames;
  if (detail.empty() && !meshes.empty()) {
    detail = {meshes.frames().front().frame, meshes.frames().back().frame};
  }
  for (std::size_t i = 0; i < meshes.frames().size(); ++i) {
    const int f = meshes.frames()[i].frame;
    TriangleMesh mesh;
    try {
      mesh = meshes.Load(i);
    } catch (const std::exception& e) {
      h += fmt::format("<p>Frame {}: mesh not readable: {}</p>\n", f, HtmlEscape(e.what()));
      continue;
    }
    RadialMapOptions ro;
    ro.min_height_mm = 20.;
    const BulgePeak peak = FindBulgePeak(UnwrapMesh(mesh, ro));
    if (peak.ok) {
      bulge.x.push_back(time_of[f]);
      bulge.y.push_back(peak.amplitude_mm);
    }
    if (std::find(detail.begin(), detail.end(), f) != detail.end()) {
      shown[f] = {std::move(mesh), peak};
    }
  }
  Report(progress, {"report", 2, 4, "meshes"});
  double range = 1.;
  for (const auto& [f, mp] : shown) range = std::max(range, std::abs(mp.second.amplitude_mm));
  if (!shown.empty()) {
    h += "<h2>Deformation (radial deviation from " + reference_name + ")</h2>\n";
    if (!bulge.x.empty()) {
      h += chart("bulge", {bulge},
                 {"bulge amplitude", "time (s)", "peak radial deviation (mm)", 900, 400});
    }
    for (const auto& [f, mp] : shown) {
      const auto& [mesh, peak] = mp;
      h += fmt::format("<h3>Frame {} (t = {:g} s)</h3>\n", f, time_of[f]);
      if (peak.significant) {
        h += fmt::format("<p>Bulge peak {:+.2f} mm at {:.0f} mm, {:.0f}&deg;.</p>\n",
                         peak.amplitude_mm, peak.height_mm, peak.angle_deg);
      } else if (peak.ok) {
        h += fmt::format(
            "<p>No bulge: the largest outward deviation is {:+.2f} mm (below "
            "1 mm).</p>\n",
            peak.amplitude_mm);
      }
      DeformationRenderOptions dro;
      dro.width = dro.height = 360;
      dro.range_mm = range;
      dro.sections_mm = rig.specimen.sections_mm;
      dro.caption = fmt::format("frame {}  t = {:g} s", f, time_of[f]);
      h += Img(save(fmt::format("deformation_{:06d}.png", f), RenderDeformationSheet(mesh, dro)),
               "deformation");
      RadialMapOptions ro;
      ro.min_height_mm = 20.;
      h += Img(save(fmt::format("radial_map_{:06d}.png", f),
                    RenderRadialMap(UnwrapMesh(mesh, ro), range, peak)),
               "radial map");
    }
  }
  if (o.sequence && !meshes.empty()) {
    SequenceOptions so;
    so.range_mm = range;
    so.sections_mm = rig.specimen.sections_mm;
    const SequenceResult seq = RenderSequence(meshes, so, dir / "sequence", progress);
    result.sequence_frames = static_cast<int>(seq.pngs.size());
    result.animation_note = seq.animation_note;
    h += fmt::format("<h2>Sequence</h2><p>{} frames in <code>sequence/</code> ({}).</p>\n",
                     seq.pngs.size(), HtmlEscape(seq.animation_note));
    if (!seq.gif.empty()) {
      h += Img("sequence/" + seq.gif.filename().string(), "deformation over the test");
      h += "<p><a href=\"sequence/" + seq.mp4.filename().string() + "\">MP4</a></p>\n";
    }
  }
  // Cycles: the loading history, the bulge about the local axis and its onset (issue 20).
  h += CyclesSection(BuildCycleTable(record, db, ComputeBulgeHistory(record, db)), chart);
  // Processing time per frame.
  const auto timing = TimingSeries(db);
  if (any_points(timing)) {
    h += "<h2>Processing time</h2>\n";
    h += chart("processing_time", timing,
               {"processing time per frame", "frame", "seconds", 900, 400});
  }
  Report(progress, {"report", 3, 4, "renderings"});

  // The event log (alarms, failed frames, notes; core/database/event_store.h).
  const std::vector<Event> events = EventStore(db).Events();
  if (!events.empty()) {
    h += fmt::format("<h2>Event log</h2><p>{} events.</p>", events.size());
    h += "<table><tr><th class=l>UTC</th><th class=l>kind</th><th>frame</th><th>pair</th>"
         "<th class=l>what</th></tr>\n";
    for (const Event& e : events) {
      h += fmt::format(
          "<tr{}><td class=l>{}</td><td class=l>{}</td><td>{}</td><td>{}</td><td class=l>{}</td>"
          "</tr>\n",
          e.kind == EventKind::kAlarm ? " class=alarm" : "", HtmlEscape(e.utc), ToString(e.kind),
          e.frame ? std::to_string(*e.frame) : "", HtmlEscape(e.pair), HtmlEscape(e.message));
    }
    h += "</table>\n";
  }

  // Provenance.
  h += "<h2>Runs</h2><table><tr><th>run</th><th class=l>command</th><th class=l>started</th>"
       "<th class=l>status</th><th class=l>version</th><th class=l>options</th></tr>\n";
  for (const RunRow& r : runs.Runs()) {
    h += fmt::format(
        "<tr><td>{}</td><td class=l>{}</td><td class=l>{}</td><td class=l>{}</td>"
        "<td class=l>{}</td><td class=l><code>{}</code></td></tr>\n",
        r.id, HtmlEscape(r.info.command), HtmlEscape(r.started_utc), ToString(r.status),
        HtmlEscape(r.info.software_version), HtmlEscape(r.info.options_json));
  }
  h += "</table>\n</body></html>\n";
  result.html = dir / "report.html";
  WriteTextAtomically(result.html, h);
  Report(progress, {"report", 4, 4, "html"});
  return result;
}

}  // namespace tubescope
