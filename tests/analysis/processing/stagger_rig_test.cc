// The learned stagger model's training rigs and the check that refuses a rig unlike them.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "acquisition/sim/rig_family.h"
#include "acquisition/sim/sim_config.h"
#include "acquisition/sim/sim_rig.h"
#include "acquisition/sim/true_calibration.h"
#include "analysis/processing/stagger_rig.h"
#include "analysis/stagger/learned_stagger.h"
#include "core/util/error.h"
#include "core/util/options.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

StaggerRigGeometry GeometryOf(const sim::SimConfig& config) {
  const sim::SimRig rig(config);
  return MeasureStaggerRigGeometry(rig.rig(), sim::TrueCalibration(rig));
}

void Check(const sim::SimConfig& config) {
  const sim::SimRig rig(config);
  CheckStaggerModelCoversRig(DefaultStaggerModel(), rig.rig(), sim::TrueCalibration(rig));
}

TEST(StaggerRig, GeometryIsThePairsSeparationTheirDistanceAndTheTube) {
  sim::SimConfig c = sim::Preset("default", 11);
  const StaggerRigGeometry g = GeometryOf(c);
  std::printf("default: %.2f deg apart, %.1f / %.1f mm, D %.0f mm\n", g.pair_separation_deg,
              g.distance_mm.at(0), g.distance_mm.at(1), g.diameter_mm);
  EXPECT_NEAR(g.pair_separation_deg, 2. * c.pair_azimuth_deg, 1.);
  for (double d : g.distance_mm) EXPECT_NEAR(d, c.distance_mm, 0.05 * c.distance_mm);
  EXPECT_DOUBLE_EQ(g.diameter_mm, c.nominal_diameter_mm);
  c.pair_azimuth_deg = 55.;
  EXPECT_NEAR(GeometryOf(c).pair_separation_deg, 110., 1.);
}

TEST(StaggerRig, TheShippedModelServesTheRigsItWasTrainedFor) {
  // The training records' rigs (models/README.md: these presets, seeds 11 and 12, processed
  // with the exact calibration), and the envelope they give, which the model's JSON holds.
  StaggerRigEnvelope trained;
  for (const char* preset : {"default", "small-tube", "large-tube", "disturbed"}) {
    for (int seed : {11, 12}) {
      trained.Add(GeometryOf(sim::Preset(preset, seed)));
      EXPECT_NO_THROW(Check(sim::Preset(preset, seed))) << preset;
    }
  }
  std::printf("training rigs: %s\n", StaggerRigEnvelopeJson(trained).c_str());
  const auto shipped = ReadStaggerRigEnvelope(DefaultStaggerModel());
  ASSERT_TRUE(shipped.has_value());
  EXPECT_EQ(shipped->rigs, trained.rigs);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(shipped->separation_deg[k], trained.separation_deg[k], 0.01);
    EXPECT_NEAR(shipped->distance_mm[k], trained.distance_mm[k], 0.1);
    EXPECT_NEAR(shipped->diameter_mm[k], trained.diameter_mm[k], 0.1);
  }
}

TEST(StaggerRig, ARigUnlikeTheModelsIsRefusedNamingTrainStagger) {
  sim::SimConfig wide = sim::Preset("default", 11);
  wide.pair_azimuth_deg = 55.;
  try {
    Check(wide);
    FAIL() << "a rig with its pairs 110 degrees apart was accepted";
  } catch (const OptionError& e) {
    const std::string what = e.what();
    std::printf("%s\n", what.c_str());
    EXPECT_NE(what.find("110° apart"), std::string::npos) << what;
    EXPECT_NE(what.find("train-stagger"), std::string::npos) << what;
    EXPECT_NE(what.find("--stagger geometric"), std::string::npos) << what;
  }
  sim::SimConfig far = sim::Preset("default", 11);
  far.distance_mm = 1600.;
  EXPECT_THROW(Check(far), OptionError);
  sim::SimConfig thin = sim::Preset("small-tube", 11);
  thin.nominal_diameter_mm = 100.;
  EXPECT_THROW(Check(thin), OptionError);
}

TEST(StaggerRig, EnvelopeReadsBackAndAModelWithoutOneIsNotChecked) {
  const fs::path dir = fs::temp_directory_path() / "tubescope-stagger-rig-test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  StaggerRigEnvelope e;
  e.Add(GeometryOf(sim::DrawnRig(1000)));
  e.Add(GeometryOf(sim::DrawnRig(1001)));
  std::ofstream(dir / "m.json") << "{\"epochs\": 3, \"rig\": " << StaggerRigEnvelopeJson(e)
                                << "}\n";
  const auto back = ReadStaggerRigEnvelope(dir / "m.pt");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->rigs, 2);
  EXPECT_DOUBLE_EQ(back->separation_deg[0], e.separation_deg[0]);
  EXPECT_DOUBLE_EQ(back->diameter_mm[1], e.diameter_mm[1]);
  EXPECT_TRUE(back->Outside(GeometryOf(sim::DrawnRig(1000))).empty());
  EXPECT_FALSE(ReadStaggerRigEnvelope(dir / "none.pt").has_value());
  std::ofstream(dir / "bad.json") << "{\"rig\": {\"pair_separation_deg\": [90]}}\n";
  try {
    ReadStaggerRigEnvelope(dir / "bad.pt");
    FAIL() << "a malformed rig key was read";
  } catch (const Error& ex) {
    EXPECT_NE(std::string(ex.what()).find("bad.json: rig.pair_separation_deg"), std::string::npos)
        << ex.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tubescope
