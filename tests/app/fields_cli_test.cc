// The displacement and strain fields end to end: `process` on the six-frame record (pair B
// knocked from frame 3, so its points carry the stagger correction, held at the reference's
// shift until the knock) with the simulator's exact
// calibration follows the rig's material points, matches the simulator's truth of each point's
// displacement, resumes to the same bytes, and `export` writes them as CSV, HDF5 (read back by
// h5py, as a user's script would) and VTK with a ParaView time collection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include <fmt/core.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "acquisition/sim/material_truth.h"
#include "acquisition/sim/sim_rig.h"
#include "analysis/fields/field_tracker.h"
#include "analysis/fields/frame_field.h"
#include "analysis/fields/virtual_instruments.h"
#include "analysis/processing/field_processing.h"
#include "analysis/results/field_store.h"
#include "analysis/results/result_store.h"
#include "analysis/surface/specimen_frame.h"
#include "calibration/calibration.h"
#include "core/database/database.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

double Rms(const std::vector<double>& v) {
  double s = 0.;
  for (double x : v) s += x * x;
  return v.empty() ? 1e9 : std::sqrt(s / v.size());
}

// The specimen frame's rotation (world -> specimen) of the reference frame, as the fields use.
Eigen::Matrix3d ReferenceRotation(const TestRecord& record, Database& db, int frame) {
  for (const CylinderRow& c : ResultStore(db).Cylinders(frame)) {
    if (c.method != Method::kCorrected) continue;
    return MakeFieldReference(frame, c, record.rig()).specimen.T_specimen_world.linear();
  }
  ADD_FAILURE() << "no corrected cylinder for frame " << frame;
  return Eigen::Matrix3d::Identity();
}

// Displacement error RMS per component (radial, tangential, axial) of one frame's field against
// the truth of each point's material point (seen by the pair's left camera at the reference).
std::array<double, 3> DisplacementErrors(const FrameField& ref, const FrameField& f,
                                         const sim::SimRig& rig, const Eigen::Matrix3d& R) {
  const sim::Specimen s0 = rig.SpecimenAt(ref.frame), st = rig.SpecimenAt(f.frame);
  std::vector<double> e[3];
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const FieldPoint& p = f.points[i];
    if (!p.followed()) continue;
    const auto& cam = rig.cameras().at(static_cast<std::size_t>(2 * p.pair));
    const auto m = sim::SeenMaterialPoint(cam, s0, {p.left_x_px, p.left_y_px}, 10, 89.);
    if (!m) continue;
    const Eigen::Vector3d d = R * sim::MaterialDisplacement(s0, st, m->theta, m->h);
    const Eigen::Vector3d radial = Eigen::Vector3d(p.x_ref, 0., p.z_ref).normalized();
    e[0].push_back(p.u_radial_mm - d.dot(radial));
    e[1].push_back(p.u_tangential_mm - d.dot(radial.cross(Eigen::Vector3d::UnitY())));
    e[2].push_back(p.u_axial_mm - d.y());
  }
  return {Rms(e[0]), Rms(e[1]), Rms(e[2])};
}

// The CSV's rows, split at commas (a trailing empty cell kept).
std::vector<std::vector<std::string>> CsvRows(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream in(testing::ReadFile(file));
  for (std::string line; std::getline(in, line);) {
    rows.emplace_back();
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) rows.back().push_back(c);
    if (!line.empty() && line.back() == ',') rows.back().push_back("");
  }
  return rows;
}

class FieldsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    rec_ = *dir_ / "rec";
    testing::CopySixFrameRecordCalibrated(rec_);
    const auto r = testing::RunTubescope(
        {"process", rec_.string(), "--uncertainty-samples", "0", "--no-mesh-files"});
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    out_ = new std::string(r.out);
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete out_;
  }
  static testing::TempDir* dir_;
  static fs::path rec_;
  static std::string* out_;
};
testing::TempDir* FieldsCli::dir_ = nullptr;
fs::path FieldsCli::rec_;
std::string* FieldsCli::out_ = nullptr;

TEST_F(FieldsCli, FollowsTheRigsPointsWithinTheDisplacementBar) {
  EXPECT_NE(out_->find("fields (reference frame 0, "), std::string::npos) << *out_;
  EXPECT_NE(out_->find("6 made, 0 current"), std::string::npos) << *out_;
  const TestRecord record = TestRecord::Open(rec_);
  auto db = Database::Open(record.database_path());
  const std::vector<FieldFrameRow> rows = FieldStore(*db).Frames();
  ASSERT_EQ(rows.size(), 6u);
  const FrameField ref = ReadFieldFile(record.ResultPath(rows[0].path));
  const sim::SimRig rig(testing::SixFrameConfig());
  const Eigen::Matrix3d R = ReferenceRotation(record, *db, 0);
  for (const FieldFrameRow& row : rows) {
    EXPECT_EQ(row.reference_frame, 0);
    EXPECT_GT(row.points, 1500);
    EXPECT_GE(row.followed, 0.95 * row.points) << "frame " << row.frame;
    EXPECT_GE(row.with_strain, 0.8 * row.points) << "frame " << row.frame;
    ASSERT_EQ(row.cameras.size(), 4u);
    for (const FieldCameraRow& c : row.cameras) EXPECT_GT(c.median_zncc, 0.95) << c.camera;
    const FrameField f = ReadFieldFile(record.ResultPath(row.path));
    // Pair B's stagger shift: the reference's own until the knock, a new hold from frame 3.
    ASSERT_TRUE(f.shifts.has_value()) << "frame " << f.frame;
    ASSERT_EQ(f.shifts->size(), 1u);
    const AppliedShift& b = f.shifts->front();
    EXPECT_EQ(b.pair, "B");
    EXPECT_EQ(b.since_frame, f.frame < 3 ? 0 : 3) << "frame " << f.frame;
    EXPECT_EQ(b.frames, f.frame < 3 ? f.frame + 1 : f.frame - 2) << "frame " << f.frame;
    if (f.frame < 3) {
      EXPECT_EQ(b.x_mm, ref.shifts->front().x_mm) << "frame " << f.frame;
    }
    const auto e = DisplacementErrors(ref, f, rig, R);
    std::printf("frame %d: %d/%d followed, displacement error RMS %.4f %.4f %.4f mm\n", f.frame,
                row.followed, row.points, e[0], e[1], e[2]);
    for (double x : e) EXPECT_LE(x, 0.05) << "frame " << f.frame;  // the bar
    // Sigmas where measured: positive and of the matching's size (0.002-0.05 mm).
    for (const FieldPoint& p : f.points) {
      if (!p.followed() || f.frame == 0) continue;
      EXPECT_GT(p.sigma_u_radial_mm, 0.001);
      EXPECT_LT(p.sigma_u_radial_mm, 0.1);
      break;
    }
    // The principal strains' sigmas: positive, and no larger than the components' together.
    for (const FieldPoint& p : f.points) {
      if (!p.has_strain() || f.frame == 0) continue;
      const double all =
          std::sqrt(p.sigma_e_hoop * p.sigma_e_hoop + p.sigma_e_axial * p.sigma_e_axial +
                    p.sigma_e_shear * p.sigma_e_shear);
      EXPECT_GT(p.sigma_e1, 0.);
      EXPECT_GT(p.sigma_e2, 0.);
      EXPECT_LE(p.sigma_e1, all * (1. + 1e-9));
      EXPECT_LE(p.sigma_e2, all * (1. + 1e-9));
    }
  }
}

TEST_F(FieldsCli, AResumedRunGivesTheSameFieldsAndNoFieldsLeavesThemAlone) {
  const TestRecord record = TestRecord::Open(rec_);
  const fs::path last = record.ResultPath(FieldPath(5)), fourth = record.ResultPath(FieldPath(4));
  const std::string before5 = testing::ReadFile(last), before4 = testing::ReadFile(fourth);
  {
    auto db = Database::Open(record.database_path());
    db->Execute("DELETE FROM field_frames WHERE frame >= 4");
  }
  fs::remove(last);
  fs::remove(fourth);
  const auto r = testing::RunTubescope({"process", rec_.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("2 made, 4 current (kept)"), std::string::npos) << r.out;
  EXPECT_EQ(testing::ReadFile(fourth), before4) << "frame 4 seeded from frame 3's stored seeds";
  EXPECT_EQ(testing::ReadFile(last), before5);
  const auto n = testing::RunTubescope({"process", rec_.string(), "--no-fields"});
  ASSERT_EQ(n.exit_code, 0) << n.out << n.err;
  EXPECT_EQ(n.out.find("fields"), std::string::npos) << n.out;
  EXPECT_EQ(testing::ReadFile(last), before5);
}

// Paint flaking off at the bulge, with no residual limit: matches against frame 0 fail there,
// so the pairs' references move to later frames (counted), the points stay followed, and a run
// resumed after a chained frame gives the same bytes (the chain's reference images read again).
TEST(FieldsFlaking, ThePairsReferencesMoveAndAResumedChainGivesTheSameFields) {
  testing::TempDir dir;
  const fs::path rec = dir / "rec";
  testing::CopyFlakingRecordCalibrated(rec);
  const auto r = testing::RunTubescope({"process", rec.string(), "--uncertainty-samples", "0",
                                        "--no-mesh-files", "--field-max-residual", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find(" reference updates, 0 re-anchored)"), std::string::npos) << r.out;
  const TestRecord record = TestRecord::Open(rec);
  const int last = testing::FlakingConfig().frames - 1;
  std::string before[2];
  {
    auto db = Database::Open(record.database_path());
    const auto rows = FieldStore(*db).Frames();
    ASSERT_EQ(rows.size(), static_cast<std::size_t>(last + 1));
    const FieldFrameRow& end = rows.back();
    std::printf("last frame: %d of %d followed, %d reference updates\n", end.followed, end.points,
                end.reference_updates);
    EXPECT_GE(end.reference_updates, 2);
    EXPECT_GE(end.followed, 0.95 * end.points);
    for (const FieldCameraRow& c : end.cameras) EXPECT_GT(c.reference_frame, 0) << c.camera;
    for (int k = 0; k < 2; ++k)
      before[k] = testing::ReadFile(record.ResultPath(FieldPath(last - 1 + k)));
    db->Execute("DELETE FROM field_frames WHERE frame >= ?", last - 1);
  }
  fs::remove(record.ResultPath(FieldPath(last - 1)));
  fs::remove(record.ResultPath(FieldPath(last)));
  const auto again = testing::RunTubescope({"process", rec.string(), "--field-max-residual", "0"});
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("2 made"), std::string::npos) << again.out;
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(testing::ReadFile(record.ResultPath(FieldPath(last - 1 + k))), before[k])
        << "frame " << last - 1 + k;
  }
}

// The same paint with the default residual limit: the changed matches are lost ("pattern
// changed") rather than followed with the new paint's texture as error, they move no reference,
// and the points lost are those of the flaking band (40-180 mm up the tube on this record).
TEST(FieldsFlaking, ChangedPaintIsLostByTheResidualLimitAndMovesNoReference) {
  testing::TempDir dir;
  const fs::path rec = dir / "rec";
  testing::CopyFlakingRecordCalibrated(rec);
  const auto r = testing::RunTubescope(
      {"process", rec.string(), "--uncertainty-samples", "0", "--no-mesh-files"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const TestRecord record = TestRecord::Open(rec);
  const FrameField first = ReadFieldFile(record.ResultPath(FieldPath(0)));
  const FrameField end =
      ReadFieldFile(record.ResultPath(FieldPath(testing::FlakingConfig().frames - 1)));
  ASSERT_EQ(first.points.size(), end.points.size());
  EXPECT_EQ(end.reference_updates, 0);
  for (const CameraFieldStats& c : end.cameras) EXPECT_EQ(c.reference_frame, 0) << c.camera;
  int placed = 0, lost = 0, in_band = 0;
  for (std::size_t i = 0; i < end.points.size(); ++i) {
    if (!first.points[i].followed()) continue;
    ++placed;
    if (end.points[i].followed()) continue;
    ++lost;
    const double h = end.points[i].y_ref;
    if (h > 30. && h < 190.) ++in_band;
  }
  std::printf("last frame: %d of %d placed points lost, %d of them in the band\n", lost, placed,
              in_band);
  EXPECT_GT(lost, placed / 10);
  EXPECT_LT(lost, placed / 2);
  EXPECT_GE(in_band, 0.9 * lost);
}

TEST_F(FieldsCli, ExportsTheFieldsAsCsvHdf5AndVtk) {
  const fs::path csv = *dir_ / "strain.csv", h5 = *dir_ / "fields.h5", vtp = *dir_ / "vtp";
  const auto e = testing::RunTubescope({"export", rec_.string(), "--strain-csv", csv.string(),
                                        "--fields-h5", h5.string(), "--vtp", vtp.string()});
  ASSERT_EQ(e.exit_code, 0) << e.out << e.err;
  const std::string text = testing::ReadFile(csv);
  std::vector<std::string> columns;
  std::stringstream header(text.substr(0, text.find('\n')));
  for (std::string c; std::getline(header, c, ',');) columns.push_back(c);
  for (const char* c : {"frame", "point", "height_mm", "angle_deg", "u_radial_mm",
                        "u_tangential_mm", "u_axial_mm", "e_hoop", "e_axial", "e_shear", "e1", "e2",
                        "sigma_u_radial_mm", "sigma_e_hoop", "sigma_e_axial"}) {
    EXPECT_NE(std::find(columns.begin(), columns.end(), c), columns.end()) << c;
  }
  const TestRecord record = TestRecord::Open(rec_);
  const FrameField f5 = ReadFieldFile(record.ResultPath(FieldPath(5)));
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'),
            static_cast<std::ptrdiff_t>(1 + 6 * f5.points.size()));
  // h5py reads the HDF5 export: six frame groups, the columns, frame 5's hoop strain of a point.
  std::size_t k = 0;
  while (k < f5.points.size() && !f5.points[k].has_strain()) ++k;
  ASSERT_LT(k, f5.points.size());
  const fs::path script = *dir_ / "read.py";
  std::ofstream(script) << "import h5py, sys\n"
                        << "f = h5py.File(sys.argv[1], 'r')\n"
                        << "g = f['frames/000005']\n"
                        << "print(len(f['frames']), int(g.attrs['frame']), len(g['e_hoop']), "
                        << "'%.9g' % g['e_hoop'][" << k
                        << "], g['u_radial_mm'].attrs['units'].decode())\n";
  const auto py = testing::RunCommand({"/usr/bin/python3", script.string(), h5.string()});
  ASSERT_EQ(py.exit_code, 0) << py.out << py.err;
  char expected[128];
  std::snprintf(expected, sizeof expected, "6 5 %zu %.9g mm", f5.points.size(),
                f5.points[k].e_hoop);
  EXPECT_EQ(py.out.substr(0, py.out.find('\n')), expected);
  const std::string pvd = testing::ReadFile(vtp / "fields.pvd");
  EXPECT_EQ(std::count(pvd.begin(), pvd.end(), '\n'), 11) << pvd;  // 5 lines + 6 data sets
  EXPECT_NE(pvd.find("file=\"fields_000005.vtp\""), std::string::npos) << pvd;
  EXPECT_GT(fs::file_size(vtp / "fields_000005.vtp"), 10000u);
}

// Virtual gauges from the command line: one at the last frame's peak hoop strain reads a
// hoop strain there (zero at the reference), one where no pair sees the tube has no value and
// says why in its note column, and a malformed gauge is refused naming it.
TEST_F(FieldsCli, ExportsVirtualGaugesAndSaysWhyOneHasNoValue) {
  const TestRecord record = TestRecord::Open(rec_);
  const FrameField f5 = ReadFieldFile(record.ResultPath(FieldPath(5)));
  // The largest hoop strain where a 30 mm hoop gauge has points enough.
  const FieldPoint* peak = nullptr;
  for (const FieldPoint& p : f5.points) {
    if (!p.has_strain() || (peak && p.e_hoop <= peak->e_hoop)) continue;
    const GaugeReading r =
        ReadGauge({"peak", p.y_ref, p.angle_deg, GaugeDirection::kHoop, 30.}, f5);
    if (r.strain) peak = &p;
  }
  ASSERT_NE(peak, nullptr);
  double unseen = -1.;  // an angle with no followed point within 30 degrees
  for (double a = 0.; a < 360. && unseen < 0.; a += 5.) {
    const bool near = std::any_of(f5.points.begin(), f5.points.end(), [&](const FieldPoint& p) {
      return p.followed() && std::abs(std::remainder(p.angle_deg - a, 360.)) < 30.;
    });
    if (!near) unseen = a;
  }
  ASSERT_GE(unseen, 0.);
  const fs::path csv = *dir_ / "gauges.csv";
  const std::string at_peak =
      fmt::format("peak:{:.1f}:{:.1f}:hoop:30", peak->y_ref, peak->angle_deg);
  const std::string behind = fmt::format("behind:{:.1f}:{:.1f}:axial:30", peak->y_ref, unseen);
  const std::optional<double> expected = ReadGauge(ParseGauge(at_peak), f5).strain;
  ASSERT_TRUE(expected);
  const auto e = testing::RunTubescope({"export", rec_.string(), "--gauges-csv", csv.string(),
                                        "--gauge", at_peak, "--gauge", behind});
  ASSERT_EQ(e.exit_code, 0) << e.out << e.err;
  std::printf("%s", e.out.c_str());
  const auto rows = CsvRows(csv);
  ASSERT_EQ(rows.size(), 7u);  // the header and six frames
  const std::vector<std::string> header = {"frame",         "timestamp_s", "peak",   "peak_sigma",
                                           "peak_points",   "peak_note",   "behind", "behind_sigma",
                                           "behind_points", "behind_note"};
  EXPECT_EQ(rows[0], header);
  EXPECT_NEAR(std::stod(rows[1][2]), 0., 1e-12) << "the reference frame reads zero (to rounding)";
  const double strain = std::stod(rows[6][2]), sigma = std::stod(rows[6][3]);
  EXPECT_GT(strain, 3. * sigma) << "a hoop strain at the peak, beyond its sigma";
  EXPECT_NEAR(strain, *expected, 1e-8) << "the library's reading of the same gauge";
  EXPECT_GT(sigma, 0.);
  EXPECT_EQ(rows[6][6], "") << "no value behind the tube";
  EXPECT_EQ(rows[6][8], "0");
  EXPECT_NE(rows[6][9].find("only 0 followed points"), std::string::npos) << rows[6][9];
  EXPECT_NE(e.out.find("behind at frame 5: no value"), std::string::npos) << e.out;
  const auto bad = testing::RunTubescope(
      {"export", rec_.string(), "--gauges-csv", csv.string(), "--gauge", "SG1:100:90:diagonal:5"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("gauge 'SG1:100:90:diagonal:5': direction 'diagonal' is not hoop or "
                         "axial"),
            std::string::npos)
      << bad.err;
}

// rig.yaml's gauges: and extensometers: are read beside the command line's: a record folder
// whose rig.yaml names a gauge and an extensometer (the same results through --results) exports
// them with an extensometer given on the command line, each as the library reads it; an
// extensometer with an end where no pair sees the tube has no value and says which end.
TEST_F(FieldsCli, ExportsTheRigsGaugesAndExtensometersBesideTheCommandLines) {
  const TestRecord record = TestRecord::Open(rec_);
  const FrameField f5 = ReadFieldFile(record.ResultPath(FieldPath(5)));
  const FieldPoint* mid = nullptr;  // a point with a strain, the median height's
  for (const FieldPoint& p : f5.points) {
    if (p.has_strain() && (!mid || std::abs(p.y_ref - 300.) < std::abs(mid->y_ref - 300.))) {
      mid = &p;
    }
  }
  ASSERT_NE(mid, nullptr);
  const double h = mid->y_ref, a = mid->angle_deg;
  Rig rig = record.rig();
  rig.gauges = {fmt::format("SG1:{:.1f}:{:.1f}:axial:40", h, a)};
  rig.extensometers = {fmt::format("E1:{:.1f}:{:.1f}:{:.1f}:{:.1f}", h - 60., a, h + 60., a)};
  const std::string far = fmt::format("far:{:.1f}:{:.1f}:{:.1f}:{:.1f}", h, a, h, a + 180.);
  const fs::path copy = *dir_ / "rec-with-gauges";
  fs::create_directories(copy);
  fs::create_directory_symlink(fs::absolute(rec_ / "frames"), copy / "frames");
  rig.Save(copy / "rig.yaml");
  const fs::path csv = *dir_ / "instruments.csv";
  const auto e =
      testing::RunTubescope({"export", copy.string(), "--results", (rec_ / "results").string(),
                             "--gauges-csv", csv.string(), "--extensometer", far});
  ASSERT_EQ(e.exit_code, 0) << e.out << e.err;
  std::printf("%s", e.out.c_str());
  const auto rows = CsvRows(csv);
  ASSERT_EQ(rows.size(), 7u);
  const std::vector<std::string> header = {
      "frame",  "timestamp_s",  "SG1", "SG1_sigma", "SG1_points", "SG1_note",
      "E1_mm",  "E1_mm_sigma",  "E1",  "E1_sigma",  "E1_points",  "E1_note",
      "far_mm", "far_mm_sigma", "far", "far_sigma", "far_points", "far_note"};
  EXPECT_EQ(rows[0], header);
  const VirtualInstruments in = CollectInstruments(rig, "rig.yaml", {}, {far});
  const GaugeReading g = ReadGauge(in.gauges[0], f5);
  const ExtensometerReading x = ReadExtensometer(in.extensometers[0], f5);
  ASSERT_TRUE(g.strain && x.change_mm) << g.reason << x.reason;
  EXPECT_NEAR(std::stod(rows[6][2]), *g.strain, 1e-8);
  EXPECT_EQ(std::stod(rows[1][6]), 0.) << "the reference frame reads zero";
  EXPECT_NEAR(std::stod(rows[6][6]), *x.change_mm, 1e-5);
  EXPECT_NEAR(std::stod(rows[6][8]), *x.change_mm / x.length_mm, 1e-8);
  EXPECT_GT(std::stod(rows[6][7]), 0.);
  EXPECT_NEAR(x.length_mm, 120., 0.01);
  EXPECT_EQ(rows[6][12], "") << "no value for an end behind the tube";
  EXPECT_NE(rows[6][17].find("second end"), std::string::npos) << rows[6][17];
  EXPECT_NE(e.out.find("1 gauges and 2 extensometers over 6 frames"), std::string::npos) << e.out;
  // A bad entry in rig.yaml is named by its file and key.
  rig.extensometers.push_back("E2:100:90:100:90");
  rig.Save(copy / "rig.yaml");
  const auto bad =
      testing::RunTubescope({"export", copy.string(), "--results", (rec_ / "results").string(),
                             "--gauges-csv", csv.string()});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("rig.yaml: extensometers[1]: extensometer 'E2:100:90:100:90': its two "
                         "ends are the same point"),
            std::string::npos)
      << bad.err;
}

// A data logger's export of `reading` (camera time s, µε): 10 samples a second, linear between
// the readings (held 10 s before the first and after the last), on a clock `offset` s behind the
// cameras', with title lines, a units row and a temperature column.
std::string LoggerCsv(const std::vector<std::pair<double, double>>& reading, double offset) {
  std::string csv = "Data logger export\nSpecimen CFST-1\nTime,SG1,Temp\ns,µε,°C\n";
  for (double t = reading.front().first - 10.; t <= reading.back().first + 10.; t += 0.1) {
    std::size_t k = 1;
    while (k + 1 < reading.size() && reading[k].first < t) ++k;
    const auto& [t0, v0] = reading[k - 1];
    const auto& [t1, v1] = reading[k];
    const double v = v0 + (v1 - v0) * std::clamp((t - t0) / (t1 - t0), 0., 1.);
    csv += fmt::format("{:.2f},{:.3f},21.5\n", t - offset, v);
  }
  return csv;
}

// A data logger's export beside the virtual gauges: a logger CSV (title lines, a units row in
// µε, a temperature column that is no channel) recording the virtual gauge SG1's strain on a
// clock 7.3 s behind the cameras' is imported with --sync auto; the offset found joins it
// within a frame (well within: 0.5 s), `export --gauges-csv` writes the logger's reading beside
// SG1's with their difference, the report draws them together; a file without a strain unit is
// refused naming it.
TEST_F(FieldsCli, AGaugeLoggersExportIsJoinedBesideItsVirtualGauge) {
  const TestRecord record = TestRecord::Open(rec_);
  Rig rig = record.rig();
  const FrameField f5 = ReadFieldFile(record.ResultPath(FieldPath(5)));
  const FieldPoint* peak = f5.PeakHoop();
  ASSERT_NE(peak, nullptr);
  rig.gauges = {fmt::format("SG1:{:.1f}:{:.1f}:hoop:40", peak->y_ref, peak->angle_deg)};
  const fs::path copy = *dir_ / "rec-with-logger";
  fs::create_directories(copy);
  fs::create_directory_symlink(fs::absolute(rec_ / "frames"), copy / "frames");
  fs::copy(rec_ / "results", copy / "results", fs::copy_options::recursive);
  rig.Save(copy / "rig.yaml");
  // The virtual gauge's readings at the frames' times, then the log (LoggerCsv).
  const GaugeSpec sg1 = ParseGauge(rig.gauges[0]);
  const TestRecord rec = TestRecord::Open(copy);
  auto db = Database::Open(rec.database_path());
  std::vector<std::pair<double, double>> reading;  // camera time, µε
  for (const FieldFrameRow& r : FieldStore(*db).Frames()) {
    const auto strain = ReadGauge(sg1, ReadFieldFile(rec.ResultPath(r.path))).strain;
    ASSERT_TRUE(strain);
    reading.emplace_back(RunStore(*db).Frames()[static_cast<std::size_t>(r.frame)].timestamp_s,
                         1e6 * *strain);
  }
  db.reset();
  const double offset = 7.3, interval = reading[1].first - reading[0].first;
  const std::string csv = LoggerCsv(reading, offset);
  const fs::path log = *dir_ / "logger.csv";
  std::ofstream(log) << csv;
  const auto imp = testing::RunTubescope(
      {"gauge-log", "import", copy.string(), "--csv", log.string(), "--sync", "auto"});
  ASSERT_EQ(imp.exit_code, 0) << imp.out << imp.err;
  std::printf("%s", imp.out.c_str());
  const std::size_t at = imp.out.find("frames at ");
  ASSERT_NE(at, std::string::npos) << imp.out;
  const double found = std::stod(imp.out.substr(at + 10));
  EXPECT_LT(std::abs(found - offset), std::min(0.5, interval)) << imp.out;
  EXPECT_NE(imp.out.find("SG1 (µε, beside its virtual gauge)"), std::string::npos) << imp.out;
  EXPECT_EQ(imp.out.find("Temp ("), std::string::npos) << "a temperature is no channel";
  const fs::path out = *dir_ / "with-logger.csv";
  const auto e = testing::RunTubescope({"export", copy.string(), "--gauges-csv", out.string()});
  ASSERT_EQ(e.exit_code, 0) << e.out << e.err;
  const auto rows = CsvRows(out);
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_EQ(rows[0][6], "SG1_logger");
  EXPECT_EQ(rows[0][7], "SG1_difference");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_FALSE(rows[i][6].empty()) << "frame " << rows[i][0] << " inside the log";
    EXPECT_NEAR(std::stod(rows[i][6]), std::stod(rows[i][2]), 20e-6) << "frame " << rows[i][0];
    EXPECT_NEAR(std::stod(rows[i][7]), 0., 20e-6) << "frame " << rows[i][0];
  }
  // The report draws SG1 beside its logger (both colours in its chart) with their difference.
  const fs::path report = *dir_ / "logger-report";
  const auto rep = testing::RunTubescope(
      {"report", copy.string(), "--out", report.string(), "--stationary", "0:2"});
  ASSERT_EQ(rep.exit_code, 0) << rep.out << rep.err;
  const std::string html = testing::ReadFile(report / "report.html");
  EXPECT_NE(html.find("Virtual gauges</h2>"), std::string::npos);
  EXPECT_NE(html.find("SG1: virtual against logger, RMS difference"), std::string::npos);
  EXPECT_NE(html.find("SG1: noise floor "), std::string::npos) << "frames 1-2 as stationary";
  const cv::Mat chart = cv::imread((report / "gauge_SG1_time.png").string());
  ASSERT_FALSE(chart.empty());
  for (const cv::Vec3b& bgr : {cv::Vec3b(220, 100, 30), cv::Vec3b(20, 120, 230)}) {
    cv::Mat near;
    cv::inRange(chart, bgr - cv::Vec3b(30, 30, 30), bgr + cv::Vec3b(30, 30, 30), near);
    EXPECT_GT(cv::countNonZero(near), 50) << bgr;
  }
  std::ofstream(log) << "Time,SG1\n0,1\n1,2\n2,3\n";
  const auto bad = testing::RunTubescope(
      {"gauge-log", "import", copy.string(), "--csv", log.string(), "--offset", "0"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("logger.csv:1: no strain channel found"), std::string::npos) << bad.err;
}

// The measurement report from the command line: its Markdown's tables and a CSV per table, each
// figure the record's own (the calibration's focal lengths and baselines, the run's subset, the
// noise floor's command's figures, one agreement row per field frame: pair B, knocked by
// millimetres, is off the common cylinder until the stagger correction).
TEST_F(FieldsCli, TheMeasurementReportFillsItsTablesFromTheRecord) {
  const fs::path md = *dir_ / "mr" / "measurement.md";
  fs::create_directories(md.parent_path());
  const auto r = testing::RunTubescope(
      {"measurement-report", rec_.string(), "--out", md.string(), "--stationary", "0:2"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::printf("%s", r.out.c_str());
  const std::string text = testing::ReadFile(md);
  for (const char* heading : {"## Cameras and lenses", "## Stereo geometry", "## Analysis settings",
                              "## Noise floor", "## The pairs' agreement", "## Bias between"}) {
    EXPECT_NE(text.find(heading), std::string::npos) << heading;
  }
  const Calibration cal = Calibration::Load(TestRecord::Open(rec_).calibration_yaml_path());
  const auto cameras = CsvRows(md.parent_path() / "measurement_cameras.csv");
  ASSERT_EQ(cameras.size(), 5u);
  EXPECT_EQ(cameras[1][0], "cam0");
  EXPECT_NEAR(std::stod(cameras[1][5]), cal.Camera("cam0")->K.at<double>(0, 0), 0.05);
  const auto pairs = CsvRows(md.parent_path() / "measurement_pairs.csv");
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_NEAR(std::stod(pairs[1][1]), cal.pairs[0].baseline_mm, 0.05);
  EXPECT_GT(std::stod(pairs[1][2]), 1.);  // a stereo angle
  EXPECT_GT(std::stod(pairs[1][5]), 0.);  // an image scale
  EXPECT_NE(text.find("| subset size | 25 px ("), std::string::npos);
  EXPECT_NE(text.find("| stagger shift between the pairs | each frame's estimate, held while it "
                      "stays within 0.15 mm"),
            std::string::npos);
  const auto noise = CsvRows(md.parent_path() / "measurement_noise_floor.csv");
  ASSERT_GE(noise.size(), 4u);
  const auto nf = testing::RunTubescope({"noise-floor", rec_.string(), "--frames", "0:2"});
  const std::size_t all = nf.out.find("\nall ");
  ASSERT_NE(all, std::string::npos) << nf.out;
  EXPECT_EQ(noise[1][0], "all");
  EXPECT_NE(nf.out.substr(all, nf.out.find('\n', all + 1) - all).find(noise[1][3]),
            std::string::npos)
      << noise[1][3] << " in " << nf.out;
  const auto agreement = CsvRows(md.parent_path() / "measurement_pair_agreement.csv");
  ASSERT_EQ(agreement.size(), 7u);  // the header and six frames
  EXPECT_EQ(agreement[6][0], "5");
  EXPECT_GT(std::stod(agreement[6][1]), 2. * std::stod(agreement[6][2]))
      << "pair B knocked: its points off the cylinder until the stagger correction";
  EXPECT_GT(std::stod(agreement[6][5]), 1.) << "the knock's shift, mm";
  // This rig's pairs follow no point in common (each point within 45 degrees of both cameras'
  // rays): the bias table says so rather than printing a number.
  EXPECT_EQ(CsvRows(md.parent_path() / "measurement_pair_bias.csv").size(), 1u);
  EXPECT_NE(text.find("the pairs' views do not overlap on the tube"), std::string::npos);
  const auto bad = testing::RunTubescope(
      {"measurement-report", rec_.string(), "--out", md.string(), "--stationary", "2"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("option --stationary = 2: expected A:B"), std::string::npos) << bad.err;
}

// The noise floor from the command line: its table and the JSON a script reads (the keys the
// docs name, every figure positive), and a malformed range or one without fields is refused
// naming it.
TEST_F(FieldsCli, TheNoiseFloorCommandPrintsItsTableAndWritesItsJson) {
  const fs::path json = *dir_ / "noise.json";
  const fs::path plot = *dir_ / "noise.png";
  const auto r = testing::RunTubescope({"noise-floor", rec_.string(), "--frames", "0:2", "--json",
                                        json.string(), "--plot", plot.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  // The plot: the chart's size, its three curves' colours present.
  const cv::Mat img = cv::imread(plot.string());
  ASSERT_EQ(img.cols, 900);
  ASSERT_EQ(img.rows, 500);
  for (const cv::Vec3b& bgr : {cv::Vec3b(220, 100, 30), cv::Vec3b(20, 120, 230)}) {
    cv::Mat near;
    cv::inRange(img, bgr - cv::Vec3b(30, 30, 30), bgr + cv::Vec3b(30, 30, 30), near);
    EXPECT_GT(cv::countNonZero(near), 100) << bgr;
  }
  EXPECT_NE(r.out.find("noise floor over 2 stationary frames (1-2"), std::string::npos) << r.out;
  const fs::path script = *dir_ / "read_noise.py";
  std::ofstream(script) << "import json, sys\n"
                        << "j = json.load(open(sys.argv[1]))\n"
                        << "d, s = j['displacement_std_mm'], j['strain_std']\n"
                        << "v = [d['radial'], d['tangential'], d['axial'], s['e_hoop'], "
                        << "s['e_axial'], s['e_shear']]\n"
                        << "print(len(j['frames']), all(x > 0 for x in v), len(j['rows']), "
                        << "'%7.4f' % d['radial'])\n";
  const auto py = testing::RunCommand({"/usr/bin/python3", script.string(), json.string()});
  ASSERT_EQ(py.exit_code, 0) << py.out << py.err;
  ASSERT_GT(py.out.size(), 12u) << py.out;
  EXPECT_EQ(py.out.substr(0, 12), "2 True 20  0") << py.out;  // 4 scopes x (stored + 4 windows)
  // The table's first row (all points, the stored strain) prints the JSON's radial figure.
  const std::string radial = py.out.substr(10, 7);
  const std::size_t all = r.out.find("\nall ");
  ASSERT_NE(all, std::string::npos) << r.out;
  EXPECT_NE(r.out.substr(all, r.out.find('\n', all + 1) - all).find(radial), std::string::npos)
      << radial << " in " << r.out;
  const auto bad = testing::RunTubescope({"noise-floor", rec_.string(), "--frames", "3:1"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("option --frames = 3:1: expected A:B"), std::string::npos) << bad.err;
  const auto beyond = testing::RunTubescope({"noise-floor", rec_.string(), "--frames", "4:9"});
  EXPECT_NE(beyond.exit_code, 0);
  EXPECT_NE(beyond.err.find("2 of frames 4-9 have a field"), std::string::npos) << beyond.err;
}

TEST_F(FieldsCli, TheReportShowsTheStrainOverTimeAndItsMaps) {
  const fs::path out = *dir_ / "report";
  const auto r = testing::RunTubescope(
      {"report", rec_.string(), "--out", out.string(), "--stationary", "0:2"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string html = testing::ReadFile(out / "report.html");
  EXPECT_NE(html.find("<h2 id=strain>Displacement and strain</h2>"), std::string::npos);
  // The measurement report's tables, the noise floor of the given frames among them.
  EXPECT_NE(html.find("Measurement report</h2>"), std::string::npos);
  EXPECT_NE(html.find("<h3>Stereo geometry</h3>"), std::string::npos);
  EXPECT_NE(html.find("over frames 0-2 (the reference frame left out)"), std::string::npos);
  EXPECT_NE(html.find("strain_hoop_time.png"), std::string::npos);
  // The maps of the first and last frames; the last frame's hoop map is coloured where the
  // points were followed (not only grey and white).
  for (const char* f : {"strain_hoop_000000.png", "strain_axial_000005.png"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const cv::Mat map = cv::imread((out / "strain_hoop_000005.png").string());
  ASSERT_FALSE(map.empty());
  int coloured = 0;
  for (int y = 0; y < map.rows; ++y) {
    for (int x = 0; x < map.cols; ++x) {
      const cv::Vec3b p = map.at<cv::Vec3b>(y, x);
      coloured += std::abs(p[2] - p[0]) > 40;  // red or blue, not grey or white
    }
  }
  EXPECT_GT(coloured, 5000) << "the hoop map shows no strain";
}

}  // namespace
}  // namespace tubescope
