// Processing options: every struct lists every field (so the options stored with a run are
// complete), the defaults pass their checks, bad values fail naming the option, and the JSON
// stored with a run reads back to the same options.
#include <gtest/gtest.h>

#include "analysis/fit/cylinder_search.h"
#include "analysis/monitoring/metrics.h"
#include "analysis/processing/record_processing.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

Rig TwoPairRig() {
  Rig rig;
  rig.pairs = {{"A", 0, 1}, {"B", 2, 3}};
  return rig;
}

TEST(ProcessingOptions, EveryStructListsEveryField) {
  EXPECT_TRUE(options::ListsEveryField<StereoOptions>());
  EXPECT_TRUE(options::ListsEveryField<FilterOptions>());
  EXPECT_TRUE(options::ListsEveryField<StaggerOptions>());
  EXPECT_TRUE(options::ListsEveryField<CylinderFitOptions>());
  EXPECT_TRUE(options::ListsEveryField<MeshOptions>());
  EXPECT_TRUE(options::ListsEveryField<HeightFieldOptions>());
  EXPECT_TRUE(options::ListsEveryField<CircleFitOptions>());
  EXPECT_TRUE(options::ListsEveryField<SectionOptions>());
  EXPECT_TRUE(options::ListsEveryField<PipelineOptions>());
  EXPECT_TRUE(options::ListsEveryField<ProcessOptions>());
  EXPECT_TRUE(options::ListsEveryField<CylinderSearchOptions>());
  EXPECT_TRUE(options::ListsEveryField<MatchOptions>());
}

TEST(ProcessingOptions, DefaultsPassTheirChecks) {
  const ProcessOptions defaults;  // a named object: GCC 12 warns on the temporary's strings
  EXPECT_NO_THROW(defaults.Check(TwoPairRig()));
  EXPECT_EQ(defaults.pipeline.mesher, "height_field");
  EXPECT_EQ(defaults.pipeline.filter.outlier, "grid");
  EXPECT_NO_THROW(CylinderSearchOptions{}.Check());
  EXPECT_NO_THROW(MatchOptions{}.Check());
  EXPECT_EQ(defaults.pipeline.cylinder.max_points, 4000u);
}

std::string CheckError(const ProcessOptions& o) {
  try {
    o.Check(TwoPairRig());
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}

TEST(ProcessingOptions, BadValuesFailNamingTheOption) {
  const ProcessOptions defaults;  // assigned back, not `o = {}` (GCC 12 false warning)
  ProcessOptions o;
  o.pipeline.stereo.block_size = 4;
  EXPECT_EQ(CheckError(o),
            "option pipeline.stereo.block_size = 4: expected an odd number from 1 to 11");
  o = defaults;
  o.pipeline.reference_pair = "C";
  EXPECT_EQ(CheckError(o),
            "option pipeline.reference_pair = 'C': expected a pair of the rig (A, B)");
  o = defaults;
  o.pipeline.stagger.to_height_mm = 100.;
  EXPECT_NE(CheckError(o).find("pipeline.stagger.to_height_mm"), std::string::npos);
  o = defaults;
  o.pipeline.mesh.poisson_depth = 30;
  EXPECT_NE(CheckError(o).find("pipeline.mesh.poisson_depth"), std::string::npos);
  o = defaults;
  o.pipeline.section.circle.min_points = 1;
  EXPECT_NE(CheckError(o).find("pipeline.section.circle.min_points"), std::string::npos);
  o = defaults;
  o.pipeline.filter.voxel_mm = -1.;
  EXPECT_NE(CheckError(o).find("pipeline.filter.voxel_mm"), std::string::npos);
  o = defaults;
  o.first_frame = 5;
  o.last_frame = 2;
  EXPECT_NE(CheckError(o).find("last_frame"), std::string::npos);
  o = defaults;
  o.jobs = 0;
  EXPECT_NE(CheckError(o).find("jobs"), std::string::npos);
  o = defaults;
  o.pipeline.mesher = "marching";
  EXPECT_EQ(CheckError(o), "option pipeline.mesher = 'marching': expected height_field or poisson");
  o = defaults;
  o.pipeline.filter.outlier = "median";
  EXPECT_NE(CheckError(o).find("pipeline.filter.outlier"), std::string::npos);
  o = defaults;
  o.pipeline.height_field.cell_mm = 0.;
  EXPECT_NE(CheckError(o).find("pipeline.height_field.cell_mm"), std::string::npos);
  o = defaults;
  o.pipeline.stagger.covariance_cluster_slices = 0;
  EXPECT_NE(CheckError(o).find("pipeline.stagger.covariance_cluster_slices"), std::string::npos);
}

TEST(ProcessingOptions, StoredJsonReadsBackToTheSameOptions) {
  ProcessOptions o;
  o.pipeline.stereo.block_size = 5;
  o.pipeline.stereo.speckle_range = 3;
  o.pipeline.filter.smooth_radius_mm = 2.25;
  o.pipeline.stagger.slices = 9;
  o.pipeline.stagger.ovalization = false;
  o.pipeline.cylinder.trim_sigma = 2.5;
  o.pipeline.mesh.min_fragment_fraction = 0.05;
  o.pipeline.section.circle.huber_mm = 0.3;
  o.pipeline.reference_pair = "B";
  o.pipeline.min_pair_points = 1234;
  o.first_frame = 2;
  o.jobs = 1;
  const std::string json = OptionsJson(o);
  for (const char* key : {"speckle_range", "trim_sigma", "min_fragment_fraction", "min_pair_points",
                          "max_arc_angle_deg", "normal_neighbours"}) {
    EXPECT_NE(json.find(std::string("\"") + key + "\""), std::string::npos) << key << ": " << json;
  }
  EXPECT_EQ(json.find("prefer_direction"), std::string::npos) << "runtime field stored";
  const ProcessOptions back = ProcessOptionsFromJson(json);
  EXPECT_EQ(OptionsJson(back), json);
  EXPECT_EQ(back.pipeline.stereo.block_size, 5);
  EXPECT_FALSE(back.pipeline.stagger.ovalization);
  EXPECT_EQ(back.pipeline.min_pair_points, 1234u);
  EXPECT_EQ(back.first_frame, 2);
  EXPECT_FALSE(back.last_frame.has_value());
}

// A run stored before issue 16 has no mesher, outlier or max_points_per_pair key (before issue
// 18 no matcher, before its fourth part no curvature_response, before its sixth no
// fit_weights, before issue 19's mend no covariance_cluster_slices): it read back as today's
// defaults (height field, grid test, 1000 points, DIC, each subset's response, weighted fits,
// 4 slices a cluster) and so did not reproduce.
TEST(ProcessingOptions, OlderRunsReadBackWithWhatTheyUsed) {
  const ProcessOptions back =
      ProcessOptionsFromJson(R"({"pipeline": {"stereo": {"block_size": 5}}, "jobs": 1})");
  EXPECT_EQ(back.pipeline.stereo.block_size, 5);
  EXPECT_EQ(back.pipeline.mesher, "poisson");
  EXPECT_EQ(back.pipeline.filter.outlier, "sor");
  EXPECT_EQ(back.pipeline.stagger.max_points_per_pair, 100000000);
  EXPECT_EQ(back.pipeline.stereo.matcher, "sgbm");
  EXPECT_EQ(back.pipeline.stereo.curvature_response, "uniform");
  EXPECT_EQ(back.pipeline.fit_weights, "none");
  EXPECT_EQ(back.pipeline.stagger.covariance_cluster_slices, 1);
  // Issue 18's stagger-only weights were stored as "sigma" before the fits had weights.
  EXPECT_EQ(
      ProcessOptionsFromJson(R"({"pipeline": {"fit_weights": "sigma"}})").pipeline.fit_weights,
      "stagger");
  // The stagger's slices are stored with every run (paper 002's 12 x 4 mm until the band was
  // tiled): a run that has them keeps them.
  const ProcessOptions tiled =
      ProcessOptionsFromJson(R"({"pipeline": {"stagger": {"slices": 12, "thickness_mm": 4.0}}})");
  EXPECT_EQ(tiled.pipeline.stagger.slices, 12);
  EXPECT_EQ(tiled.pipeline.stagger.thickness_mm, 4.);
  const ProcessOptions today = ProcessOptionsFromJson(OptionsJson(ProcessOptions{}));
  EXPECT_EQ(today.pipeline.mesher, "height_field");
  EXPECT_EQ(today.pipeline.filter.outlier, "grid");
  EXPECT_EQ(today.pipeline.stagger.max_points_per_pair, 1000);
  EXPECT_EQ(today.pipeline.stereo.matcher, "dic");
  EXPECT_EQ(today.pipeline.stereo.curvature_response, "subset");
  EXPECT_EQ(today.pipeline.fit_weights, "fits");
  EXPECT_EQ(today.pipeline.stagger.slices, 44);
  EXPECT_EQ(today.pipeline.stagger.covariance_cluster_slices, 4);
}

}  // namespace
}  // namespace tubescope
