// Virtual extensometers read the change of distance between two material points from the
// followed points' displacements around each end: on a tube whose field is known (a radial
// expansion, a hoop stretch, an axial shortening, with noise) along a generator and across a
// chord, within their sigma; an end over lost points gives no value and says why; the rig's and
// the command line's instruments are collected by unique name, a bad one named by file and key.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/fields/virtual_instruments.h"
#include "core/util/error.h"
#include "tests/analysis/fields/tube_field.h"

namespace tubescope {
namespace {

constexpr double kR = testing::kTubeRadiusMm;
using testing::Tube;

TEST(VirtualExtensometer, ReadsTheChangeOfDistanceBetweenItsEndsWithinItsSigma) {
  // Along the generator at 0 degrees from 100 to 300 mm: only the axial shortening changes it.
  const FrameField field = Tube(0.005, 5);
  const ExtensometerReading g = ReadExtensometer(ParseExtensometer("E1:100:0:300:0"), field);
  ASSERT_TRUE(g.change_mm) << g.reason;
  EXPECT_NEAR(g.length_mm, 200., 1e-9);
  EXPECT_NEAR(*g.change_mm, -0.2, 4. * g.sigma_mm);
  EXPECT_GT(g.sigma_mm, 0.);
  EXPECT_LT(g.sigma_mm, 0.005);
  EXPECT_GE(g.points, 4);
  // A chord at 300 mm from 0 to 90 degrees: the ends move out by 0.2 mm and the second along
  // the hoop by 0.0005 R pi / 2.
  const FrameField exact = Tube(0., 0);
  const ExtensometerReading c = ReadExtensometer(ParseExtensometer("C:300:0:300:90"), exact);
  ASSERT_TRUE(c.change_mm) << c.reason;
  const double t = 0.0005 * kR * M_PI / 2.;
  const double now = std::hypot(kR + 0.2 + t, kR + 0.2);  // (R+0.2, 0) to (-t, R+0.2) in x, z
  EXPECT_NEAR(c.length_mm, kR * std::sqrt(2.), 1e-9);
  EXPECT_NEAR(*c.change_mm, now - kR * std::sqrt(2.), 1e-6);
}

TEST(VirtualExtensometer, AnEndOverLostPointsHasNoValueAndSaysWhich) {
  FrameField field = Tube(0., 0);
  for (FieldPoint& p : field.points) {
    if (p.y_ref > 400.) p.x = p.y = p.z = std::nan("");
  }
  const ExtensometerReading r = ReadExtensometer(ParseExtensometer("E:200:90:500:90"), field);
  EXPECT_FALSE(r.change_mm);
  EXPECT_NE(r.reason.find("second end (500 mm, 90 deg) has only 0 followed points"),
            std::string::npos)
      << r.reason;
  EXPECT_TRUE(ReadExtensometer(ParseExtensometer("E:200:90:390:90"), field).change_mm);
}

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(VirtualExtensometer, SpecsAreCollectedByUniqueNameAndABadOneIsNamed) {
  const ExtensometerSpec e = ParseExtensometer("E2:100:-90:400.5:-90");
  EXPECT_EQ(e.name, "E2");
  EXPECT_EQ(e.angle1_deg, -90.);
  EXPECT_EQ(e.height2_mm, 400.5);
  EXPECT_NE(Message([] { ParseExtensometer("E:100:0:100:360"); }).find("the same point"),
            std::string::npos);
  EXPECT_NE(Message([] {
              ParseExtensometer("E:100:0:1o0:0");
            }).find("the second height '1o0' is not a number"),
            std::string::npos);
  EXPECT_NE(Message([] { ParseExtensometer("E:100:0:200"); }).find("expected NAME:HEIGHT1_MM"),
            std::string::npos);

  Rig rig;
  rig.gauges = {"SG1:150:90:hoop:10"};
  rig.extensometers = {"E1:100:90:500:90"};
  const VirtualInstruments in = CollectInstruments(rig, "rig.yaml", {"SG2:300:0:axial:20"}, {});
  ASSERT_EQ(in.gauges.size(), 2u);
  EXPECT_EQ(in.gauges[1].name, "SG2");
  ASSERT_EQ(in.extensometers.size(), 1u);
  EXPECT_EQ(in.extensometers[0].height2_mm, 500.);
  EXPECT_NE(Message([&] {
              CollectInstruments(rig, "rig.yaml", {}, {"SG1:0:0:100:0"});
            }).find("'SG1' is given twice"),
            std::string::npos);
  rig.gauges.push_back("SG3:150:90:shear:10");
  const std::string bad = Message([&] { CollectInstruments(rig, "rig.yaml", {}, {}); });
  EXPECT_EQ(bad.rfind("rig.yaml: gauges[1]: gauge 'SG3:150:90:shear:10'", 0), 0u) << bad;
  EXPECT_EQ(Message([] {
              CollectInstruments({}, "rig.yaml", {"SG1:0:0:hoop"}, {});
            }).rfind("gauge 'SG1:0:0:hoop'", 0),
            0u);
}

}  // namespace
}  // namespace tubescope
