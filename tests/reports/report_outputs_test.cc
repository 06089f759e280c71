// What `tubescope report` and `export` hand to people and to other tools, on a synthetic
// processed record: the HTML report loaded in headless Chromium (its screenshot shows the
// charts and renderings), charts as SVG, the Fig. 21 bars and the processing-time curves, the
// frame sequence with its GIF / MP4 (ffmpeg), .vtp meshes ParaView reads (read back here with
// VTK's reader), and a bulge threshold that keeps an undeformed frame from reporting a bulge.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <regex>

#include <fmt/core.h>

#include "analysis/results/result_store.h"
#include "core/database/event_store.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "core/util/subprocess.h"
#include "reports/chart.h"
#include "reports/frame_meshes.h"
#include "reports/frame_sequence.h"
#include "reports/html_report.h"
#include "reports/mesh_export.h"
#include "reports/radial_map_render.h"
#include "reports/store_series.h"
#include "tests/reports/pixels.h"
#include "tests/reports/synthetic_record.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {
namespace fs = std::filesystem;

using testing::CountNear;

std::string Hex(const unsigned char rgb[3]) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
  return buf;
}

// The synthetic record's report with one rig alarm in its event log (its text to be escaped).
ReportResult ReportWithAnAlarm(const fs::path& where) {
  const auto dir = testing::MakeSyntheticRecord(where);
  const TestRecord record = TestRecord::Open(dir);
  auto store = Database::Open(record.database_path());
  EventStore(*store).Add({EventKind::kAlarm, 2, "B", "pair B jumped 4.00 mm <between> frames", {}});
  return WriteReport(record, *store, ReportOptions{});
}

TEST(ReportOutputs, HtmlLoadsInHeadlessChromium) {
  const auto chromium = FindOnPath("chromium");
  ASSERT_TRUE(chromium) << "chromium is not installed (scripts/install-deps installs it)";
  testing::TempDir tmp;
  const ReportResult r = ReportWithAnAlarm(tmp / "rec");
  ASSERT_TRUE(fs::exists(r.html));
  EXPECT_EQ(r.frames_done, 3);
  // The event log lists the alarm, escaped.
  EXPECT_NE(testing::ReadFile(r.html).find("<h2 id=event-log>Event log</h2>"), std::string::npos);
  EXPECT_NE(testing::ReadFile(r.html).find("jumped 4.00 mm &lt;between&gt; frames"),
            std::string::npos);
  // Every image the page refers to is there.
  const std::string html = testing::ReadFile(r.html);
  const std::regex src("src=\"([^\"]+)\"");
  int images = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), src); it != std::sregex_iterator();
       ++it, ++images) {
    EXPECT_TRUE(fs::exists(r.html.parent_path() / (*it)[1].str())) << (*it)[1].str();
  }
  EXPECT_GE(images, 10);
  for (const char* svg :
       {"diameter_150.svg", "stagger.svg", "metric_MAE.svg", "processing_time.svg", "bulge.svg"}) {
    EXPECT_TRUE(fs::exists(r.html.parent_path() / svg)) << svg;
  }

  const fs::path shot = tmp / "page.png";
  const int rc =
      RunProgram({"timeout", "180", chromium->string(), "--headless", "--no-sandbox",
                  "--disable-gpu", "--hide-scrollbars", "--no-first-run",
                  "--user-data-dir=" + (tmp / "profile").string(), "--window-size=1400,6000",
                  "--screenshot=" + shot.string(), "file://" + fs::absolute(r.html).string()},
                 tmp / "chromium.out", tmp / "chromium.err");
  ASSERT_EQ(rc, 0) << testing::ReadFile(tmp / "chromium.err");
  const cv::Mat page = cv::imread(shot.string());
  ASSERT_FALSE(page.empty()) << testing::ReadFile(tmp / "chromium.err");
  EXPECT_EQ(page.cols, 1400);
  // The charts' curves and the renderings' red bulge are on the page: the images loaded.
  const unsigned char red[3] = {180, 4, 38};
  const int corrected = CountNear(page, kCorrectedRgb),
            uncorrected = CountNear(page, kUncorrectedRgb), bulge = CountNear(page, red, 50);
  std::printf("screenshot %dx%d: corrected-blue %d, uncorrected-orange %d, bulge-red %d px\n",
              page.cols, page.rows, corrected, uncorrected, bulge);
  EXPECT_GT(corrected, 1000);
  EXPECT_GT(uncorrected, 1000);
  EXPECT_GT(bulge, 200);
  if (const char* keep = std::getenv("TUBESCOPE_KEEP_RENDERINGS")) {
    cv::imwrite(std::string(keep) + "/report_page.png", page);
  }
}

// The report as an analyst opens it in a 1400 px window: the summary first (inside the first
// 900 px screen), then the contents, then the details, and nothing wider than the window.
// Chromium lays the page out and writes what it measured into the title (--dump-dom).
TEST(ReportOutputs, OpensWithTheSummaryInsideTheFirstScreenAndNoSideScroll) {
  const auto chromium = FindOnPath("chromium");
  ASSERT_TRUE(chromium) << "chromium is not installed (scripts/install-deps installs it)";
  testing::TempDir tmp;
  const ReportResult r = ReportWithAnAlarm(tmp / "rec");
  std::string html = testing::ReadFile(r.html);
  const auto summary = html.find("id=summary"), contents = html.find("id=contents"),
             details = html.find("<h2 id=rig>");
  ASSERT_NE(summary, std::string::npos);
  EXPECT_LT(summary, contents);
  EXPECT_LT(contents, details) << "the contents before the details";
  EXPECT_NE(html.find("<th class=l>rig alarms</th><td class=l><b>1</b>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"#event-log\">Event log</a>"), std::string::npos);
  EXPECT_EQ(html.find("metric_MRE"), std::string::npos) << "one metric chart, not four";

  const std::string probe =
      "<script>const e = document.documentElement;"
      "document.title = e.scrollWidth + ' ' + e.clientWidth + ' ' + "
      "Math.round(document.getElementById('summary').getBoundingClientRect().bottom);</script>";
  html.insert(html.rfind("</body>"), probe);
  const fs::path page = r.html.parent_path() / "probe.html";
  testing::WriteFile(page, html);
  const int rc = RunProgram(
      {"timeout", "180", chromium->string(), "--headless", "--no-sandbox", "--disable-gpu",
       "--no-first-run", "--user-data-dir=" + (tmp / "profile").string(), "--window-size=1400,900",
       "--virtual-time-budget=10000", "--dump-dom", "file://" + fs::absolute(page).string()},
      tmp / "dom.html", tmp / "chromium.err");
  ASSERT_EQ(rc, 0) << testing::ReadFile(tmp / "chromium.err");
  const std::string dom = testing::ReadFile(tmp / "dom.html");
  std::smatch m;
  const std::regex title("<title>(\\d+) (\\d+) (\\d+)</title>");
  ASSERT_TRUE(std::regex_search(dom, m, title)) << dom.substr(0, 400);
  const int scroll_width = std::stoi(m[1]), client_width = std::stoi(m[2]),
            summary_bottom = std::stoi(m[3]);
  std::printf("page %d px wide in a %d px window; the summary ends at %d px\n", scroll_width,
              client_width, summary_bottom);
  EXPECT_LE(scroll_width, client_width) << "the page scrolls sideways";
  EXPECT_LE(summary_bottom, 900) << "the summary is not inside the first screen";
}

TEST(ReportOutputs, ChartSvgBarsAndTimings) {
  testing::TempDir tmp;
  const auto dir = testing::MakeSyntheticRecord(tmp / "rec");
  const TestRecord record = TestRecord::Open(dir);
  auto store = Database::Open(record.database_path());

  // Fig. 21: per-section bars of a metric, uncorrected beside corrected.
  SectionMetrics a{150., Method::kCorrected, Estimator::kMesh, 3, 0, 0.4, 0.2, 0.1, 0.25};
  SectionMetrics b{150., Method::kUncorrected, Estimator::kFit, 3, 0, 3.1, 1.6, 0.8, 2.0};
  SectionMetrics b2{450., Method::kUncorrected, Estimator::kFit, 3, 0, 2.1, 1.2, 0.6, 1.5};
  SectionMetrics c{450., Method::kCorrected, Estimator::kMesh, 3, 0, 0.5, 0.3, 0.15, 0.35};
  SectionMetrics d{450., Method::kCorrected, Estimator::kFit, 3, 0, 9., 9., 9., 9.};  // not shown
  const MetricChart mc = MetricSeries({a, b, b2, c, d}, Metric::kMae);
  EXPECT_EQ(mc.categories, (std::vector<std::string>{"150 mm", "450 mm"}));
  const auto& bars = mc.series;
  ASSERT_EQ(bars.size(), 2u);
  EXPECT_EQ(bars[0].name, "uncorrected");
  EXPECT_EQ(bars[0].y, (std::vector<double>{1.6, 1.2}));
  EXPECT_EQ(bars[1].x, (std::vector<double>{1., 2.}));
  EXPECT_EQ(bars[1].y, (std::vector<double>{0.2, 0.3}));  // mesh, not the fit's 9
  const fs::path svg = tmp / "mae.svg";
  const cv::Mat img =
      RenderChart(bars, {"MAE per section", "section", "MAE (mm)", 700, 400, mc.categories}, svg);
  if (const char* keep = std::getenv("TUBESCOPE_KEEP_RENDERINGS")) {
    cv::imwrite(std::string(keep) + "/bars.png", img);
  }
  EXPECT_GT(CountNear(img, kCorrectedRgb), 1000);  // bars are filled areas
  EXPECT_GT(CountNear(img, kUncorrectedRgb), 1000);
  const std::string text = testing::ReadFile(svg);
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("MAE per section"), std::string::npos);
  EXPECT_NE(text.find(Hex(kCorrectedRgb)), std::string::npos) << "corrected colour in the SVG";

  // Processing time per frame from the stored timings.
  const auto timing = TimingSeries(*store);
  ASSERT_EQ(timing.size(), 5u);
  EXPECT_EQ(timing[0].name, "total");
  EXPECT_EQ(timing[0].x, (std::vector<double>{0., 1., 2.}));
  EXPECT_DOUBLE_EQ(timing[0].y[0], 2.9);
  EXPECT_NEAR(timing[1].y[2], 1.12, 1e-9);  // stereo + filters of frame 2
}

TEST(ReportOutputs, SequenceWithAnimation) {
  testing::TempDir tmp;
  testing::SyntheticRecordOptions so;
  so.frames = 4;
  const auto dir = testing::MakeSyntheticRecord(tmp / "rec", so);
  const TestRecord record = TestRecord::Open(dir);
  auto store = Database::Open(record.database_path());
  const FrameMeshes meshes(record, *store);
  SequenceOptions o;
  o.view_size = 240;
  const SequenceResult seq = RenderSequence(meshes, o, tmp / "seq");
  ASSERT_EQ(seq.pngs.size(), 4u);
  EXPECT_EQ(seq.pngs[3].filename(), "frame_000003.png");
  const cv::Mat last = cv::imread(seq.pngs[3].string());
  ASSERT_EQ(last.cols, 480);
  {  // the range: the last frame's 99th percentile of |deviation|
    std::vector<float> a;
    for (float v : meshes.Load(3).deviation_mm) a.push_back(std::abs(v));
    std::sort(a.begin(), a.end());
    EXPECT_NEAR(seq.range_mm, a[a.size() * 99 / 100], 1e-6);
  }
  ASSERT_TRUE(FindOnPath("ffmpeg")) << "ffmpeg is not installed (scripts/install-deps installs it)";
  ASSERT_FALSE(seq.gif.empty()) << seq.animation_note;
  EXPECT_EQ(testing::ReadFile(seq.gif).substr(0, 6), "GIF89a");
  EXPECT_EQ(testing::ReadFile(seq.mp4).substr(4, 4), "ftyp");
  // ffprobe counts the animation's frames.
  const int rc =
      RunProgram({"ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                  "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", seq.mp4.string()},
                 tmp / "probe.txt");
  ASSERT_EQ(rc, 0);
  EXPECT_EQ(std::stoi(testing::ReadFile(tmp / "probe.txt")), 4);
}

TEST(ReportOutputs, VtpExportRoundTripAndCommand) {
  const TriangleMesh m = testing::BulgedCylinderMesh(100., 3., 200., 45., 60, 40);
  testing::TempDir tmp;
  SaveVtp(m, tmp / "m.vtp");
  const TriangleMesh back = LoadVtp(tmp / "m.vtp");
  ASSERT_EQ(back.vertices.size(), m.vertices.size());
  ASSERT_EQ(back.faces.size(), m.faces.size());
  ASSERT_EQ(back.deviation_mm.size(), m.deviation_mm.size());
  for (std::size_t i = 0; i < m.vertices.size(); i += 97) {
    EXPECT_FLOAT_EQ(back.vertices[i].y(), m.vertices[i].y());
    EXPECT_FLOAT_EQ(back.deviation_mm[i], m.deviation_mm[i]);
  }
  EXPECT_EQ(back.faces[123], m.faces[123]);
  EXPECT_THROW(LoadVtp(tmp / "missing.vtp"), InputError);

  const auto dir = testing::MakeSyntheticRecord(tmp / "rec");
  const auto r = testing::RunTubescope(
      {"export", dir.string(), "--vtp", (tmp / "vtp").string(), "--csv", (tmp / "d.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int f = 0; f < 3; ++f) {
    const TriangleMesh v = LoadVtp(tmp / "vtp" / fmt::format("{:06d}.vtp", f));
    float top = -1e9f;
    for (float d : v.deviation_mm) top = std::max(top, d);
    EXPECT_NEAR(top, 3. * f, 0.1) << "frame " << f;  // 0, 3, 6 mm bulge
  }
  EXPECT_TRUE(fs::exists(tmp / "d.csv"));
  const auto none = testing::RunTubescope({"export", dir.string()});
  EXPECT_NE(none.exit_code, 0);
  EXPECT_NE(none.err.find("give --csv FILE, --frames-csv FILE, --cycles-csv FILE, --strain-csv "
                          "FILE, --fields-h5 FILE, --gauges-csv FILE and/or --vtp DIR"),
            std::string::npos)
      << none.err;
  // The meshes' time collection for ParaView, one data set a frame.
  const std::string pvd = testing::ReadFile(tmp / "vtp" / "meshes.pvd");
  EXPECT_NE(pvd.find("file=\"000002.vtp\""), std::string::npos) << pvd;
}

TEST(ReportOutputs, WeakGeometryFlagReachesTheExportAndTheReport) {
  testing::TempDir tmp;
  testing::SyntheticRecordOptions so;
  so.weak_flag = "+X laser-line crossing: 2 points within ±7.5 mm (needs 9), sigma from ±30 mm";
  const auto dir = testing::MakeSyntheticRecord(tmp / "rec", so);
  const auto r = testing::RunTubescope({"export", dir.string(), "--csv", (tmp / "d.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = testing::ReadFile(tmp / "d.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header.substr(header.rfind(',') + 1), "diameter_flag");
  // The flag's commas are quoted (RFC 4180), on the last frame's 150 mm row only.
  EXPECT_NE(csv.find("\n2,120.000,150,"), std::string::npos) << csv;
  const std::string row = csv.substr(csv.find("\n2,120.000,150,") + 1);
  EXPECT_EQ(row.substr(0, row.find('\n')).substr(row.find(",\"") + 1), "\"" + so.weak_flag + "\"");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '"'), 2);

  const TestRecord record = TestRecord::Open(dir);
  auto store = Database::Open(record.database_path());
  const std::string html = testing::ReadFile(WriteReport(record, *store, ReportOptions{}).html);
  EXPECT_NE(html.find("<h2 id=weak-geometry>Weak geometry</h2><p>1 corrected diameter(s)"),
            std::string::npos);
  EXPECT_NE(html.find("sigma from ±30 mm"), std::string::npos);
}

TEST(ReportOutputs, NoBulgeOnAnUndeformedFrame) {
  const TriangleMesh flat = testing::BulgedCylinderMesh(101.5, 0.4, 300., 0., 180, 130);
  const BulgePeak small = FindBulgePeak(UnwrapMesh(flat));
  EXPECT_TRUE(small.ok);
  EXPECT_FALSE(small.significant);
  const TriangleMesh bulged = testing::BulgedCylinderMesh(101.5, 3., 300., 0., 180, 130);
  EXPECT_TRUE(FindBulgePeak(UnwrapMesh(bulged)).significant);
}

}  // namespace
}  // namespace tubescope
