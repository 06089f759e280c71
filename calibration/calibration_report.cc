#include "calibration/calibration_report.h"

#include <fmt/core.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>

#include "calibration/record_calibration.h"
#include "core/util/error.h"
#include "core/util/html.h"
#include "core/util/version.h"

namespace fs = std::filesystem;

namespace tubescope {
namespace {

// What each pair's calibration covariance means for a disparity, over the image.
std::string UncertaintySection(const CalibrationSummary& run) {
  std::string html =
      "<h2>Calibration uncertainty</h2><p>From each pair's calibration covariance (its own "
      "least-squares problem, the corner noise estimated from its residuals): the standard "
      "deviation of where a point at the depth of the world origin, seen at a left-image "
      "position, projects into the right camera, along x (a disparity error) and y (across the "
      "epipolar line), px. For scale: the DIC matcher's matching sigma is ~0.01 px.</p>\n";
  for (const PairQuality& q : run.pairs) {
    if (q.projection_sigma.empty()) {
      html += fmt::format("<p>Pair {}: no covariance (see the warnings).</p>\n", q.id);
      continue;
    }
    html += fmt::format(
        "<p>Pair {}: corner noise {:.3f} px, depth {:.0f} mm. Each cell: sigma x / y px at that "
        "left-image position.</p><table>\n",
        q.id, q.corner_sigma_px, q.uncertainty_depth_mm);
    float row_y = -1.f;
    for (const ProjectionSigma& s : q.projection_sigma) {
      if (s.left_px.y != row_y) {
        html += row_y < 0.f ? "<tr>" : "</tr>\n<tr>";
        row_y = s.left_px.y;
      }
      html += fmt::format("<td title='left ({:.0f}, {:.0f})'>{:.3f} / {:.3f}</td>", s.left_px.x,
                          s.left_px.y, s.x_px, s.y_px);
    }
    html += "</tr></table>\n";
  }
  return html;
}

const char* VerdictColor(Verdict v) {
  switch (v) {
    case Verdict::kGood:
      return "#1a7f37";
    case Verdict::kMarginal:
      return "#b08800";
    case Verdict::kBad:
      return "#cf222e";
  }
  return "#000";
}

void WriteCoverage(const CameraQuality& q, const fs::path& file) {
  cv::Mat img = cv::imread(q.sample_image.string(), cv::IMREAD_GRAYSCALE);
  if (img.empty()) return;
  cv::Mat color;
  cv::cvtColor(img / 2, color, cv::COLOR_GRAY2BGR);
  // Grid of the coverage cells.
  for (int i = 1; i < 8; ++i) {
    cv::line(color, {i * color.cols / 8, 0}, {i * color.cols / 8, color.rows}, {90, 90, 90}, 1);
  }
  for (int i = 1; i < 6; ++i) {
    cv::line(color, {0, i * color.rows / 6}, {color.cols, i * color.rows / 6}, {90, 90, 90}, 1);
  }
  for (const cv::Point2f& p : q.corners) cv::circle(color, p, 4, {0, 220, 255}, -1, cv::LINE_AA);
  cv::putText(
      color,
      fmt::format("{}: {} corners, coverage {:.0f} %", q.id, q.corners.size(), 100. * q.coverage),
      {20, 50}, cv::FONT_HERSHEY_SIMPLEX, 1.5, {255, 255, 255}, 3, cv::LINE_AA);
  cv::Mat small;
  cv::resize(color, small, {}, 0.5, 0.5, cv::INTER_AREA);
  cv::imwrite(file.string(), small);
}

void WriteHistogram(const CalibrationSummary& run, const fs::path& file) {
  std::vector<double> errors;
  for (const CameraQuality& q : run.cameras) {
    for (const ViewStatus& v : q.views) {
      if (v.view != "world" &&
          (v.state == ViewStatus::State::kUsed || v.state == ViewStatus::State::kDropped)) {
        errors.push_back(v.error_px);
      }
    }
  }
  const int w = 800, h = 360, left = 60, bottom = 50, bins = 20;
  double top = 0.;
  for (double e : errors) top = std::max(top, e);
  top = std::max(top * 1.05, 0.1);
  std::vector<int> counts(bins, 0);
  for (double e : errors) counts[std::min(bins - 1, static_cast<int>(e / top * bins))]++;
  const int max_count = std::max(1, *std::max_element(counts.begin(), counts.end()));
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const int plot_w = w - left - 20, plot_h = h - bottom - 40;
  for (int b = 0; b < bins; ++b) {
    const int x0 = left + b * plot_w / bins, x1 = left + (b + 1) * plot_w / bins - 2;
    const int y1 = h - bottom, y0 = y1 - counts[b] * plot_h / max_count;
    cv::rectangle(img, {x0, y0}, {x1, y1}, {200, 120, 40}, cv::FILLED);
  }
  cv::line(img, {left, h - bottom}, {w - 20, h - bottom}, {0, 0, 0}, 1);
  cv::line(img, {left, h - bottom}, {left, 40}, {0, 0, 0}, 1);
  for (int k = 0; k <= 4; ++k) {
    const int x = left + k * plot_w / 4;
    cv::putText(img, fmt::format("{:.2f}", top * k / 4), {x - 15, h - bottom + 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::putText(img, fmt::format("{}", max_count), {10, 48}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "per-view reprojection RMS (px), all cameras", {left, h - 12},
              cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "views", {10, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  cv::imwrite(file.string(), img);
}

}  // namespace

void WriteCalibrationReport(const TestRecord& record, const CalibrationSummary& run) {
  const fs::path dir = record.ResultPath("calibration");
  fs::create_directories(dir);
  for (const CameraQuality& q : run.cameras) WriteCoverage(q, dir / ("coverage_" + q.id + ".png"));
  WriteHistogram(run, dir / "error_histogram.png");
  std::string html =
      R"(<!DOCTYPE html><html><head><meta charset="utf-8"><title>TubeScope calibration</title>
<style>body{font-family:sans-serif;margin:2em;max-width:1200px}table{border-collapse:collapse;margin:1em 0}
td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}th{background:#f4f4f4}td.l{text-align:left}
.v{font-weight:bold;color:#fff;padding:2px 8px;border-radius:4px}img{max-width:48%;margin:4px}</style></head><body>
)";
  html +=
      fmt::format("<h1>Calibration of {}</h1>\n", HtmlEscape(record.root().filename().string()));
  html += fmt::format(
      "<p>Overall verdict: <span class=v style='background:{}'>{}</span> &nbsp; "
      "({:.1f} s, TubeScope {})</p>\n",
      VerdictColor(run.verdict), ToString(run.verdict), run.seconds, HtmlEscape(SoftwareVersion()));
  html +=
      "<h2>Cameras</h2><table><tr><th>camera</th><th>verdict</th><th>views used</th>"
      "<th>RMS px</th><th>coverage</th><th>&sigma; fx</th><th>&sigma; cx</th><th>&sigma; cy</th>"
      "<th>world PnP px</th><th>PnP vs stereo mm / deg</th><th class=l>notes</th></tr>\n";
  for (const CameraQuality& q : run.cameras) {
    auto sd = [&](std::size_t i) { return i < q.std_dev.size() ? q.std_dev[i] : 0.; };
    std::string notes;
    for (const auto& n : q.notes) notes += HtmlEscape(n) + "<br>";
    html += fmt::format(
        "<tr><td class=l>{}</td><td><span class=v style='background:{}'>{}</span></td><td>{}</td>"
        "<td>{:.3f}</td><td>{:.0f} "
        "%</td><td>{:.2f}</td><td>{:.2f}</td><td>{:.2f}</td><td>{:.3f}</td>"
        "<td>{:.2f} / {:.3f}</td><td class=l>{}</td></tr>\n",
        q.id, VerdictColor(q.verdict), ToString(q.verdict), q.views_used, q.rms_px,
        100. * q.coverage, sd(0), sd(2), sd(3), q.world_pnp_rms_px, q.world_pnp_vs_stereo_mm,
        q.world_pnp_vs_stereo_deg, notes);
  }
  html +=
      "</table><h2>Stereo pairs</h2><table><tr><th>pair</th><th>verdict</th><th>views</th>"
      "<th>RMS px</th><th>baseline mm</th><th>epipolar RMS / max px</th>"
      "<th>world residual RMS / max mm</th><th class=l>notes</th></tr>\n";
  for (const PairQuality& q : run.pairs) {
    std::string notes;
    for (const auto& n : q.notes) notes += HtmlEscape(n) + "<br>";
    for (const auto& d : q.dropped) notes += "dropped " + HtmlEscape(d) + "<br>";
    html += fmt::format(
        "<tr><td class=l>{}</td><td><span class=v style='background:{}'>{}</span></td><td>{}</td>"
        "<td>{:.3f}</td><td>{:.2f}</td><td>{:.3f} / {:.3f}</td><td>{:.3f} / {:.3f}</td>"
        "<td class=l>{}</td></tr>\n",
        q.id, VerdictColor(q.verdict), ToString(q.verdict), q.views_used, q.rms_px, q.baseline_mm,
        q.epipolar_rms_px, q.epipolar_max_px, q.world_residual_rms_mm, q.world_residual_max_mm,
        notes);
  }
  html += "</table>\n" + UncertaintySection(run);
  html += "<h2>Coverage</h2>\n";
  for (const CameraQuality& q : run.cameras) {
    html += fmt::format("<img src='coverage_{}.png' alt='coverage of {}'>\n", q.id, q.id);
  }
  html += "<h2>Per-view errors</h2><img src='error_histogram.png' alt='error histogram'>\n";
  if (!run.warnings.empty()) {
    html += "<h2>Warnings</h2><ul>\n";
    for (const auto& w : run.warnings) html += "<li>" + HtmlEscape(w) + "</li>\n";
    html += "</ul>\n";
  }
  html +=
      "<h2>Views</h2><table><tr><th>camera</th><th>view</th><th class=l>file</th><th>state</th>"
      "<th>error px</th><th class=l>reason</th></tr>\n";
  for (const CameraQuality& q : run.cameras) {
    for (const ViewStatus& v : q.views) {
      html += fmt::format(
          "<tr><td class=l>{}</td><td class=l>{}</td><td class=l>{}</td><td>{}</td>"
          "<td>{:.3f}</td><td class=l>{}</td></tr>\n",
          q.id, v.view, HtmlEscape(v.file), ToString(v.state), v.error_px, HtmlEscape(v.reason));
    }
  }
  html += "</table><p>Thresholds: docs/calibration.md.</p></body></html>\n";
  std::ofstream out(dir / "report.html", std::ios::binary);
  out << html;
  if (!out) throw Error((dir / "report.html").string() + ": cannot write");
}

}  // namespace tubescope
