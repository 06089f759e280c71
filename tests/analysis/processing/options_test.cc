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
  EXPECT_EQ(defaults.pipeline.mesher, Mesher::kHeightField);
  EXPECT_EQ(defaults.pipeline.filter.outlier, OutlierTest::kGrid);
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
  o.pipeline.height_field.cell_mm = 0.;
  EXPECT_NE(CheckError(o).find("pipeline.height_field.cell_mm"), std::string::npos);
  o = defaults;
  o.pipeline.stagger.covariance_cluster_slices = 0;
  EXPECT_NE(CheckError(o).find("pipeline.stagger.covariance_cluster_slices"), std::string::npos);
}

std::string JsonError(const std::string& json) {
  try {
    ProcessOptionsFromJson(json);
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}

// Every mode is stored by its name; a name the mode does not have is one line naming the option
// and the names it has.
TEST(ProcessingOptions, ModesAreStoredByNameAndOtherNamesAreRefused) {
  EXPECT_EQ(JsonError(R"({"pipeline": {"mesher": "marching"}})"),
            "option pipeline.mesher = 'marching': expected height_field or poisson");
  EXPECT_EQ(JsonError(R"({"pipeline": {"filter": {"outlier": "median"}}})"),
            "option pipeline.filter.outlier = 'median': expected grid, sor or none");
  EXPECT_EQ(JsonError(R"({"pipeline": {"stereo": {"matcher": "bm"}}})"),
            "option pipeline.stereo.matcher = 'bm': expected sgbm or dic");
  EXPECT_EQ(JsonError(R"({"pipeline": {"stereo": {"dic_images": "both"}}})"),
            "option pipeline.stereo.dic_images = 'both': expected rectified or raw");
  EXPECT_EQ(JsonError(R"({"pipeline": {"stereo": {"curvature_response": "none"}}})"),
            "option pipeline.stereo.curvature_response = 'none': expected subset or uniform");
  EXPECT_EQ(JsonError(R"({"pipeline": {"stagger_method": "average"}})"),
            "option pipeline.stagger_method = 'average': expected geometric, learned or both");
  EXPECT_EQ(JsonError(R"({"pipeline": {"fit_weights": "some"}})"),
            "option pipeline.fit_weights = 'some': expected none, fits, stagger or all");
  EXPECT_EQ(JsonError(R"({"pipeline": {"mesher": 3}})"),
            "option pipeline.mesher = '3': expected height_field or poisson");

  ProcessOptions o;
  o.pipeline.mesher = Mesher::kPoisson;
  o.pipeline.filter.outlier = OutlierTest::kNone;
  o.pipeline.stereo.matcher = Matcher::kSgbm;
  o.pipeline.stereo.dic_images = DicImages::kRaw;
  o.pipeline.stereo.curvature_response = CurvatureModel::kUniform;
  o.pipeline.stagger_method = StaggerMode::kBoth;
  o.pipeline.fit_weights = FitWeights::kAll;
  const std::string json = OptionsJson(o);
  for (const char* stored : {R"("mesher":"poisson")", R"("outlier":"none")", R"("matcher":"sgbm")",
                             R"("dic_images":"raw")", R"("curvature_response":"uniform")",
                             R"("stagger_method":"both")", R"("fit_weights":"all")"}) {
    EXPECT_NE(json.find(stored), std::string::npos) << stored << " in " << json;
  }
  EXPECT_EQ(OptionsJson(ProcessOptionsFromJson(json)), json);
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
  const ProcessOptions back = ProcessOptionsFromJson(json);
  EXPECT_EQ(OptionsJson(back), json);
  EXPECT_EQ(back.pipeline.stereo.block_size, 5);
  EXPECT_FALSE(back.pipeline.stagger.ovalization);
  EXPECT_EQ(back.pipeline.min_pair_points, 1234u);
  EXPECT_EQ(back.first_frame, 2);
  EXPECT_FALSE(back.last_frame.has_value());
}

// A run stored by an earlier version lacks the keys added since (mesher, outlier,
// max_points_per_pair, matcher, keep_height_curvature, curvature_response, fit_weights,
// covariance_cluster_slices): it reads back with what that version used (Poisson, SOR, every
// point, SGBM, no height curvature, the uniform response, unweighted fits, one slice a
// cluster), not with today's defaults, so that it reproduces.
TEST(ProcessingOptions, OlderRunsReadBackWithWhatTheyUsed) {
  const ProcessOptions back =
      ProcessOptionsFromJson(R"({"pipeline": {"stereo": {"block_size": 5}}, "jobs": 1})");
  EXPECT_EQ(back.pipeline.stereo.block_size, 5);
  EXPECT_EQ(back.pipeline.mesher, Mesher::kPoisson);
  EXPECT_EQ(back.pipeline.filter.outlier, OutlierTest::kSor);
  EXPECT_EQ(back.pipeline.stagger.max_points_per_pair, 100000000);
  EXPECT_EQ(back.pipeline.stereo.matcher, Matcher::kSgbm);
  EXPECT_FALSE(back.pipeline.height_field.keep_height_curvature);
  EXPECT_EQ(back.pipeline.stereo.curvature_response, CurvatureModel::kUniform);
  EXPECT_EQ(back.pipeline.fit_weights, FitWeights::kNone);
  EXPECT_EQ(back.pipeline.stagger.covariance_cluster_slices, 1);
  // The stagger-only weights were stored as "sigma" before the other fits had weights.
  EXPECT_EQ(
      ProcessOptionsFromJson(R"({"pipeline": {"fit_weights": "sigma"}})").pipeline.fit_weights,
      FitWeights::kStagger);
  // A run that has the stagger's slices keeps them (paper 002's 12 x 4 mm, say).
  const ProcessOptions tiled =
      ProcessOptionsFromJson(R"({"pipeline": {"stagger": {"slices": 12, "thickness_mm": 4.0}}})");
  EXPECT_EQ(tiled.pipeline.stagger.slices, 12);
  EXPECT_EQ(tiled.pipeline.stagger.thickness_mm, 4.);
  const ProcessOptions today = ProcessOptionsFromJson(OptionsJson(ProcessOptions{}));
  EXPECT_EQ(today.pipeline.mesher, Mesher::kHeightField);
  EXPECT_EQ(today.pipeline.filter.outlier, OutlierTest::kGrid);
  EXPECT_EQ(today.pipeline.stagger.max_points_per_pair, 1000);
  EXPECT_EQ(today.pipeline.stereo.matcher, Matcher::kDic);
  EXPECT_TRUE(today.pipeline.height_field.keep_height_curvature);
  EXPECT_EQ(today.pipeline.stereo.curvature_response, CurvatureModel::kSubset);
  EXPECT_EQ(today.pipeline.fit_weights, FitWeights::kFits);
  EXPECT_EQ(today.pipeline.stagger.slices, 44);
  EXPECT_EQ(today.pipeline.stagger.covariance_cluster_slices, 4);
}

}  // namespace
}  // namespace tubescope
