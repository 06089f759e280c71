// VTK line charts rendered offscreen (xvfb-run): the three curves of the paper's Fig. 20 are
// all there, each in its own colour.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdlib>

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"
#include "core/util/error.h"
#include "reports/chart.h"
#include "reports/store_series.h"
#include "tests/reports/pixels.h"

namespace tubescope {
namespace {

using testing::CountNear;

TEST(Chart, ThreeCurvesInDistinctColours) {
  ChartSeries unc{"uncorrected", {}, {}, {}, ChartStyle::kLine},
      cor{"corrected", {}, {}, {}, ChartStyle::kLine},
      laser{"laser", {}, {}, {}, ChartStyle::kMarkers};
  for (int i = 0; i < 3; ++i) {
    unc.rgb[i] = kUncorrectedRgb[i];
    cor.rgb[i] = kCorrectedRgb[i];
    laser.rgb[i] = kLaserRgb[i];
  }
  for (int f = 0; f < 12; ++f) {
    const double t = 60. * f, d = 203.3 + 0.5 * f;
    unc.x.push_back(t);
    unc.y.push_back(d - (f >= 6 ? 3.2 : 0.));
    cor.x.push_back(t);
    cor.y.push_back(d + 0.1);
    laser.x.push_back(t);
    laser.y.push_back(d + 0.05 * std::sin(f));
  }
  ChartOptions o;
  o.title = "diameter at 150 mm";
  o.x_title = "time (s)";
  o.y_title = "diameter (mm)";
  const cv::Mat img = RenderChart({unc, cor, laser}, o);
  ASSERT_EQ(img.cols, 900);
  ASSERT_EQ(img.rows, 500);
  const int n_unc = CountNear(img, kUncorrectedRgb), n_cor = CountNear(img, kCorrectedRgb),
            n_laser = CountNear(img, kLaserRgb);
  std::printf("pixels: uncorrected %d, corrected %d, laser %d\n", n_unc, n_cor, n_laser);
  EXPECT_GT(n_unc, 300);
  EXPECT_GT(n_cor, 300);
  EXPECT_GT(n_laser, 50);
  if (const char* keep = std::getenv("TUBESCOPE_KEEP_RENDERINGS")) {
    cv::imwrite(std::string(keep) + "/chart.png", img);
  }
  // Without the uncorrected series its colour is gone (the legend swatch too).
  const cv::Mat two = RenderChart({cor, laser}, o);
  EXPECT_LT(CountNear(two, kUncorrectedRgb), 10);
}

TEST(Chart, DiameterSeriesFromTheStore) {
  auto store = Database::Open(":memory:");
  RunStore(*store).RegisterFrames({{0, 0.}, {1, 60.}, {2, 120.}});
  const auto run = RunStore(*store).BeginRun({"process", "test", "{}"});
  for (int f = 0; f < 2; ++f) {  // frame 2 stays pending: not charted
    FrameRows r;
    r.frame = f;
    r.run_id = run;
    r.measurements = {{f, 150., 203. + f, Method::kCorrected, Estimator::kMesh, {}},
                      {f, 150., 202. + f, Method::kCorrected, Estimator::kFit, {}},
                      {f, 150., 200. + f, Method::kUncorrected, Estimator::kFit, {}},
                      {f, 450., 190., Method::kCorrected, Estimator::kMesh, {}}};
    ResultStore(*store).CommitFrame(r);
  }
  const std::vector<LaserReading> laser = {
      {0., 150., 203.1, 2}, {60., 150., 204.2, 3}, {0., 450., 190.2, 4}};
  const auto s = DiameterSeries(*store, laser, 150.);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].name, "uncorrected");
  EXPECT_EQ(s[0].y, (std::vector<double>{200., 201.}));  // fit: no uncorrected mesh
  EXPECT_EQ(s[1].y, (std::vector<double>{203., 204.}));  // mesh preferred over fit
  EXPECT_EQ(s[1].x, (std::vector<double>{0., 60.}));
  EXPECT_EQ(s[2].y, (std::vector<double>{203.1, 204.2}));
  EXPECT_EQ(s[2].style, ChartStyle::kMarkers);
}

// The +-2 sigma band: a translucent area between its bounds around the curve, drawn
// where the diameters have a sigma (the store's band series), absent where none has.
TEST(Chart, SigmaBandIsFilledBetweenItsBounds) {
  auto store = Database::Open(":memory:");
  RunStore(*store).RegisterFrames({{0, 0.}, {1, 60.}, {2, 120.}});
  const auto run = RunStore(*store).BeginRun({"process", "test", "{}"});
  for (int f = 0; f < 3; ++f) {
    FrameRows r;
    r.frame = f;
    r.run_id = run;
    Measurement m{f, 150., 203. + 0.2 * f, Method::kCorrected, Estimator::kMesh, {}};
    m.sigma = SigmaBudget{.calibration_mm = 0.4, .matching_mm = 0., .stagger_mm = 0.3, .fit_mm = 0.};
    r.measurements = {m, {f, 150., 201., Method::kUncorrected, Estimator::kFit, {}}};
    ResultStore(*store).CommitFrame(r);
  }
  const auto s = DiameterSeries(*store, {}, 150.);
  ASSERT_EQ(s.size(), 4u);
  ASSERT_EQ(s[1].style, ChartStyle::kBand);
  EXPECT_EQ(s[1].y, (std::vector<double>{202., 202.2, 202.4}));  // d - 2 x 0.5
  EXPECT_EQ(s[1].y_upper, (std::vector<double>{204., 204.2, 204.4}));
  ChartOptions o;
  o.title = "diameter at 150 mm";
  const cv::Mat with = RenderChart(s, o);
  const cv::Mat without = RenderChart({s[0], s[2]}, o);
  // The band's colour: the corrected blue at alpha 70 / 255 over white.
  unsigned char tint[3];
  for (int i = 0; i < 3; ++i)
    tint[i] = static_cast<unsigned char>(255 - (255 - kCorrectedRgb[i]) * 70 / 255);
  const int band = CountNear(with, tint, 20), none = CountNear(without, tint, 20);
  std::printf("band-coloured pixels: %d with the band, %d without\n", band, none);
  if (const char* keep = std::getenv("TUBESCOPE_KEEP_RENDERINGS")) {
    cv::imwrite(std::string(keep) + "/chart_sigma_band.png", with);
  }
  EXPECT_GT(band, 20000);  // a ~2 mm tall band across the plot
  EXPECT_LT(none, 500);
  EXPECT_THROW(RenderChart({ChartSeries{"b", {1.}, {1.}, {}, ChartStyle::kBand}}, o), Error);
}

TEST(Chart, RejectsMismatchedSeries) {
  ChartSeries bad{"bad", {1., 2.}, {1.}, {}, ChartStyle::kLine};
  EXPECT_THROW(RenderChart({bad}, {}), Error);
  EXPECT_THROW(RenderChart({}, {}), Error);
}

}  // namespace
}  // namespace tubescope
