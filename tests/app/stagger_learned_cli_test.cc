// The learned stagger end to end: `process --stagger both --save-clouds` on the buckling preset (a
// preset and seed the shipped model was not trained on) stores both estimates of every frame, the
// learned one close to the truth; `train-stagger` trains on the saved clouds and writes the
// model, its provenance and its loss curve; `process --stagger learned` uses that model; the
// report compares the two estimates.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "acquisition/sim/sim_rig.h"
#include "analysis/processing/stagger_training.h"
#include "analysis/results/result_store.h"
#include "analysis/stagger/learned_stagger.h"
#include "analysis/stagger/stagger_net.h"
#include "core/database/database.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

// The learned stagger's bar: its estimate's median shift error on held-out records.
constexpr double kLearnedMedianBarMm = 0.3;

std::string ReadText(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Per method, the shift errors against the simulator's truth (pair B's cameras' shift).
std::map<std::string, std::vector<double>> Errors(const fs::path& rec, const sim::SimRig& truth) {
  auto db = Database::Open(rec / "results" / "tubescope.db");
  std::map<std::string, std::vector<double>> out;
  for (const auto& [frame, e] : ResultStore(*db).StaggerEstimates()) {
    const Eigen::Vector3d t = truth.ShiftAt(frame, "cam2");
    out[e.method].push_back(std::hypot(e.px_mm - t.x(), e.pz_mm - t.z()));
  }
  return out;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 1e9 : v[v.size() / 2];
}

// The model `model` said to be trained for pairs 30° apart: `process` on `rec` (pairs 90° apart)
// is refused with exit 2, naming the difference and train-stagger, before anything is written.
void ExpectRefusedOnAnotherRig(const fs::path& rec, const fs::path& model) {
  const fs::path tmp = model.parent_path();
  fs::copy_file(model, tmp / "narrow.pt");
  std::ofstream(tmp / "narrow.json")
      << "{\"rig\": {\"rigs\": 1, \"pair_separation_deg\": [30, 30], \"distance_mm\": "
         "[500, 2000], \"diameter_mm\": [100, 400]}}\n";
  const auto r = testing::RunTubescope({"process", rec.string(), "--force", "--frames", "0",
                                        "--stagger", "both", "--stagger-model",
                                        (tmp / "narrow.pt").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("90° apart around the axis, the model's 30-30°"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("tubescope train-stagger"), std::string::npos) << r.err;
}

TEST(StaggerLearnedCli, BothEstimatesTrainAndCompare) {
  const sim::SimRig truth(testing::BucklingConfig());
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  testing::CopyBucklingRecordCalibrated(rec);
  auto r = testing::RunTubescope({"process", rec.string(), "--jobs", "2", "--uncertainty-samples",
                                  "0", "--stagger", "both", "--save-clouds"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto errors = Errors(rec, truth);
  ASSERT_EQ(errors.at("geometric").size(), 12u);
  ASSERT_EQ(errors.at("learned").size(), 12u);
  std::printf(
      "buckling (held out), shipped model: median shift error geometric %.3f mm, "
      "learned %.3f mm (largest %.3f)\n",
      Median(errors.at("geometric")), Median(errors.at("learned")),
      *std::max_element(errors.at("learned").begin(), errors.at("learned").end()));
  EXPECT_LE(Median(errors.at("learned")), kLearnedMedianBarMm);
  EXPECT_TRUE(fs::is_regular_file(rec / "results" / "clouds" / "000011_B.pcd"));

  // The truth beside the copy, for LoadStaggerSamples and train-stagger.
  fs::create_directory_symlink(testing::BucklingRecord().string() + ".truth",
                               rec.string() + ".truth");

  // How the network is applied (learned_stagger.h): one draw of the input errs mostly by the
  // network's dependence on where the arcs lie around the axis, which the rotated draws
  // average out, and on large shifts, which the second pass takes out.
  std::vector<double> single, applied;
  const auto shipped = StaggerNet::Load(DefaultStaggerModel());
  for (const StaggerSample& s : LoadStaggerSamples(rec)) {
    single.push_back((PredictStaggerShift(s.cloud, *shipped, {1, 1}) - s.shift).norm());
    applied.push_back((PredictStaggerShift(s.cloud, *shipped, {}) - s.shift).norm());
  }
  std::printf(
      "buckling: median learned shift error %.3f mm with one draw, %.3f mm with 2 "
      "passes x 8 rotated draws (the default)\n",
      Median(single), Median(applied));
  EXPECT_LT(Median(applied), Median(single));

  // Train a (tiny) model on the saved clouds.
  const fs::path model = tmp / "m.pt";
  r = testing::RunTubescope({"train-stagger", "--records", rec.string(), "--out", model.string(),
                             "--epochs", "2", "--steps", "2", "--batch", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("best epoch"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_regular_file(model));
  const std::string json = ReadText(tmp / "m.json");
  EXPECT_NE(json.find("\"history\""), std::string::npos) << json;
  EXPECT_NE(json.find("train-stagger --records"), std::string::npos) << json;
  EXPECT_NE(json.find("\"pair_separation_deg\""), std::string::npos) << json;  // its rig
  const cv::Mat loss = cv::imread((tmp / "m.loss.png").string());
  ASSERT_FALSE(loss.empty()) << "no loss curve";
  EXPECT_GT(cv::countNonZero(loss.reshape(1) < 200), 100);  // something drawn on white

  // The trained model processes the record (the learned estimate corrects the cloud).
  r = testing::RunTubescope({"process", rec.string(), "--force", "--frames", "0:1",
                             "--uncertainty-samples", "0", "--stagger", "learned",
                             "--stagger-model", model.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  ExpectRefusedOnAnotherRig(rec, model);  // the same model, said to be for another rig

  // A model file that is not one is named.
  std::ofstream(tmp / "junk.pt") << "junk";
  r = testing::RunTubescope({"process", rec.string(), "--force", "--frames", "0", "--stagger",
                             "learned", "--stagger-model", (tmp / "junk.pt").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE((r.out + r.err).find("junk.pt"), std::string::npos) << r.out << r.err;

  // libtorch is a module opened only by the learned method: without it the geometric method
  // runs, and the learned one fails naming the module.
  ::setenv("TUBESCOPE_STAGGER_MODULE", (tmp / "no-torch.so").c_str(), 1);
  r = testing::RunTubescope({"process", rec.string(), "--force", "--frames", "0",
                             "--uncertainty-samples", "0", "--stagger", "geometric"});
  const testing::CommandResult learned = testing::RunTubescope(
      {"process", rec.string(), "--force", "--frames", "0", "--uncertainty-samples", "0",
       "--stagger", "learned"});
  ::unsetenv("TUBESCOPE_STAGGER_MODULE");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(learned.exit_code, 0);
  EXPECT_NE(learned.err.find("no-torch.so"), std::string::npos) << learned.out << learned.err;
}

TEST(StaggerLearnedCli, ReportComparesTheEstimates) {
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  testing::CopyThreeFrameRecordCalibrated(rec);
  auto r = testing::RunTubescope(
      {"process", rec.string(), "--uncertainty-samples", "0", "--stagger", "both"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  r = testing::RunTubescope({"report", rec.string(), "--out", (tmp / "report").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string html = ReadText(tmp / "report" / "report.html");
  EXPECT_NE(html.find("geometric and learned estimates"), std::string::npos);
  const cv::Mat chart = cv::imread((tmp / "report" / "stagger_methods_B.png").string());
  ASSERT_FALSE(chart.empty());
  cv::Mat hsv;
  cv::cvtColor(chart, hsv, cv::COLOR_BGR2HSV);
  cv::Mat saturated;
  cv::inRange(hsv, cv::Scalar(0, 80, 60), cv::Scalar(180, 255, 255), saturated);
  EXPECT_GT(cv::countNonZero(saturated), 200);  // the coloured curves, not just axes
}

}  // namespace
}  // namespace tubescope
