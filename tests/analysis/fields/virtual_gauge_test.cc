// Virtual strain gauges read the engineering strain of their material line from the followed
// points' displacements: on a tube whose field is known (a radial expansion, a hoop stretch, an
// axial shortening, with noise) each gauge reads its line's strain within its sigma, and a
// gauge over lost points has no value and says why.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/fields/virtual_gauge.h"
#include "core/util/error.h"
#include "tests/analysis/fields/tube_field.h"

namespace tubescope {
namespace {

constexpr double kR = testing::kTubeRadiusMm;
using testing::Tube;

TEST(VirtualGauge, ReadsItsLinesEngineeringStrainWithinItsSigma) {
  const FrameField field = Tube(0.005, 3);
  const GaugeReading hoop = ReadGauge(ParseGauge("H1:300:0:hoop:40"), field);
  ASSERT_TRUE(hoop.strain) << hoop.reason;
  const double true_hoop = 0.0025;  // (1 + 0.0005 + u_r / R) - 1, the rest second order
  EXPECT_NEAR(*hoop.strain, true_hoop, 4. * hoop.sigma);
  EXPECT_GT(hoop.sigma, 0.);
  EXPECT_LT(hoop.sigma, 300e-6);
  EXPECT_GE(hoop.points, 6);
  const GaugeReading axial = ReadGauge(ParseGauge("A1:150:90:axial:50"), field);
  ASSERT_TRUE(axial.strain) << axial.reason;
  EXPECT_NEAR(*axial.strain, -0.001, 4. * axial.sigma);
  EXPECT_LT(axial.sigma, 300e-6);
  // Without noise the readings are the field's to a microstrain.
  const FrameField exact = Tube(0., 0);
  EXPECT_NEAR(*ReadGauge(ParseGauge("H2:300:90:hoop:40"), exact).strain, true_hoop, 1e-6);
  EXPECT_NEAR(*ReadGauge(ParseGauge("A2:300:270:axial:60"), exact).strain, -0.001, 1e-6);
}

// Where the points' own strains agree with the line's fit, their mean is the reading (far less
// noisy than a fit of noisy displacements); where they do not (a strain that varies across their
// windows), the fit stays.
TEST(VirtualGauge, ReadsThePointsOwnStrainsWhereTheyAgreeWithTheLinesFit) {
  FrameField field = Tube(0.02, 7);
  const double true_hoop = 0.0025, green = ((1. + true_hoop) * (1. + true_hoop) - 1.) / 2.;
  for (FieldPoint& p : field.points) p.e_hoop = green, p.sigma_e_hoop = 20e-6;
  const GaugeReading agree = ReadGauge(ParseGauge("H:300:0:hoop:40"), field);
  ASSERT_TRUE(agree.strain) << agree.reason;
  EXPECT_NEAR(*agree.strain, true_hoop, 1e-9);
  EXPECT_DOUBLE_EQ(agree.sigma, 20e-6);
  for (FieldPoint& p : field.points) p.e_hoop = 0.02;  // far from what the displacements say
  const GaugeReading fit = ReadGauge(ParseGauge("H:300:0:hoop:40"), field);
  ASSERT_TRUE(fit.strain);
  EXPECT_NEAR(*fit.strain, true_hoop, 4. * fit.sigma);
  EXPECT_GT(fit.sigma, 100e-6) << "the line fit's sigma, from 0.02 mm of displacement noise";
}

// A strain that varies across the line (a bulge's flank: here second order in the height) is
// read at the line, not as the mean over the band beside it (which the curvature would bias by
// about 800 microstrain), for a short gauge (three points a row: second order across only) and a
// long one (the full second order).
TEST(VirtualGauge, ReadsAStrainThatVariesAcrossTheLineAtTheLine) {
  FrameField field = Tube(0.02, 11);
  const double at_line = 0.0025, curvature = 25e-6;  // mm/mm, per mm^2 of height
  for (FieldPoint& p : field.points) {
    const double dh = p.y_ref - 301., e = at_line + curvature * dh * dh;
    p.e_hoop = ((1. + e) * (1. + e) - 1.) / 2., p.sigma_e_hoop = 20e-6;
  }
  for (const char* spec : {"short:301:0:hoop:20", "long:301:0:hoop:40"}) {
    const GaugeReading r = ReadGauge(ParseGauge(spec), field);
    ASSERT_TRUE(r.strain) << spec << ": " << r.reason;
    EXPECT_NEAR(*r.strain, at_line, 1e-9) << spec;
    EXPECT_DOUBLE_EQ(r.sigma, 20e-6) << spec << ": the points' reading";
  }
}

TEST(VirtualGauge, AGaugeOverLostPointsHasNoValueAndSaysWhy) {
  FrameField field = Tube(0., 0);
  for (FieldPoint& p : field.points) {
    // Lost: everything above 400 mm, and the half of the hoop line at 200 mm past 90 degrees.
    if (p.y_ref > 400. ||
        (std::abs(p.y_ref - 200.) < 15. && p.angle_deg > 90. && p.angle_deg < 120.)) {
      p.x = p.y = p.z = std::nan("");
    }
  }
  const GaugeReading above = ReadGauge(ParseGauge("top:500:0:axial:30"), field);
  EXPECT_FALSE(above.strain);
  EXPECT_NE(above.reason.find("only 0 followed points"), std::string::npos) << above.reason;
  const GaugeReading half = ReadGauge(ParseGauge("half:200:90:hoop:40"), field);
  EXPECT_FALSE(half.strain);
  EXPECT_NE(half.reason.find("second half"), std::string::npos) << half.reason;
  EXPECT_TRUE(ReadGauge(ParseGauge("whole:200:45:hoop:40"), field).strain);
}

TEST(VirtualGauge, ASpecThatCannotBeReadNamesThePartThatIsWrong) {
  const GaugeSpec g = ParseGauge("SG3:150.5:-90:axial:5");
  EXPECT_EQ(g.name, "SG3");
  EXPECT_EQ(g.height_mm, 150.5);
  EXPECT_EQ(g.angle_deg, -90.);
  EXPECT_EQ(g.direction, GaugeDirection::kAxial);
  EXPECT_EQ(g.length_mm, 5.);
  auto message = [](const std::string& text) {
    try {
      ParseGauge(text);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("SG3:150:90:diagonal:5").find("'diagonal' is not hoop or axial"),
            std::string::npos);
  EXPECT_NE(message("SG3:1x0:90:hoop:5").find("the height '1x0' is not a number"),
            std::string::npos);
  EXPECT_NE(message("SG3:150:90:hoop").find("expected NAME:HEIGHT_MM"), std::string::npos);
  EXPECT_NE(message("SG3:150:90:hoop:0").find("not positive"), std::string::npos);
  EXPECT_NE(message("S G:150:90:hoop:5").find("commas, spaces"), std::string::npos);
}

}  // namespace
}  // namespace tubescope
