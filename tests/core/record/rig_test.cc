#include "core/record/rig.h"

#include <gtest/gtest.h>

#include <string>

#include "core/util/error.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

const char* kCameras = R"(cameras:
   - { id: cam0, pair: A, side: left,  serial: "SIM-0" }
   - { id: cam1, pair: A, side: right, serial: "SIM-1" }
   - { id: cam2, pair: B, side: left,  serial: "SIM-2" }
   - { id: cam3, pair: B, side: right, serial: "SIM-3" }
)";
const char* kBoard = R"(board:
   type: chessboard
   cols: 9
   rows: 6
   square_mm: 25.0
)";
const char* kSpecimen = R"(specimen:
   nominal_diameter_mm: 203.0
   up_world: [ 0., -1., 0. ]
   base_point_world: [ 0., 0., 0. ]
   sections_mm: [ 150., 450. ]
   roi_world: { min: [ -250., -700., -150. ], max: [ 250., 50., 350. ] }
)";
const char* kRest = R"(lasers:
   axis_world: [ 1., 0., 0. ]
acquisition:
   interval_s: 60.
)";

std::string Yaml(const std::string& cameras = kCameras, const std::string& board = kBoard,
                 const std::string& specimen = kSpecimen, const std::string& rest = kRest) {
  return "%YAML:1.0\n---\nunits: mm\n" + cameras + board + specimen + rest;
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

// Expects Rig::Parse to fail with a message naming the file, the key and the expectation.
void ExpectError(const std::string& yaml, const std::string& key, const std::string& expected) {
  try {
    Rig::Parse(yaml, "rig.yaml");
    ADD_FAILURE() << "no error for key " << key;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("rig.yaml", 0), 0u) << msg;
    EXPECT_NE(msg.find("'" + key + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(expected), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

TEST(Rig, LoadsTheSpecExample) {
  Rig rig = Rig::Parse(Yaml(), "rig.yaml");
  ASSERT_EQ(rig.cameras.size(), 4u);
  EXPECT_EQ(rig.cameras[1].id, "cam1");
  EXPECT_EQ(rig.cameras[1].side, Side::kRight);
  EXPECT_EQ(rig.cameras[3].serial, "SIM-3");
  ASSERT_EQ(rig.pairs.size(), 2u);
  EXPECT_EQ(rig.pairs[0].id, "A");
  EXPECT_EQ(rig.pairs[0].left, 0);
  EXPECT_EQ(rig.pairs[0].right, 1);
  EXPECT_EQ(rig.pairs[1].id, "B");
  EXPECT_EQ(rig.board.cols, 9);
  EXPECT_EQ(rig.board.rows, 6);
  EXPECT_DOUBLE_EQ(rig.board.square_mm, 25.0);
  EXPECT_FALSE(rig.world_board_given);
  EXPECT_EQ(rig.world_board.cols, 9);  // defaults to board
  EXPECT_DOUBLE_EQ(rig.specimen.nominal_diameter_mm, 203.0);
  EXPECT_DOUBLE_EQ(rig.specimen.up_world.y(), -1.0);
  ASSERT_EQ(rig.specimen.sections_mm.size(), 2u);
  EXPECT_DOUBLE_EQ(rig.specimen.sections_mm[1], 450.);
  EXPECT_DOUBLE_EQ(rig.specimen.roi_world.min.y(), -700.);
  EXPECT_DOUBLE_EQ(rig.specimen.roi_world.max.z(), 350.);
  EXPECT_DOUBLE_EQ(rig.lasers.axis_world.x(), 1.);
  EXPECT_DOUBLE_EQ(rig.acquisition.interval_s, 60.);
  EXPECT_DOUBLE_EQ(rig.drift.alarm_mm, 1.);  // the default without a drift: block
}

TEST(Rig, NormalizesDirectionsAndIgnoresUnknownKeys) {
  std::string yaml = Replace(Yaml(), "up_world: [ 0., -1., 0. ]", "up_world: [ 0., -2., 0. ]");
  yaml += "future_key: { a: 1 }\n";
  Rig rig = Rig::Parse(yaml, "rig.yaml");
  EXPECT_DOUBLE_EQ(rig.specimen.up_world.norm(), 1.0);
}

TEST(Rig, AcceptsMoreThanTwoPairs) {
  std::string cams = std::string(kCameras) +
                     "   - { id: cam4, pair: C, side: left,  serial: \"SIM-4\" }\n"
                     "   - { id: cam5, pair: C, side: right, serial: \"SIM-5\" }\n";
  Rig rig = Rig::Parse(Yaml(cams), "rig.yaml");
  ASSERT_EQ(rig.pairs.size(), 3u);
  EXPECT_EQ(rig.cameras[rig.pairs[2].right].id, "cam5");
}

TEST(Rig, DualCircleWorldBoard) {
  testing::TempDir dir;
  Rig rig = Rig::Parse(Yaml() +
                           "world_board: { type: dual_circles, cols: 4, rows: 11, "
                           "square_mm: 25., gap_mm: 40. }\n",
                       "rig.yaml");
  EXPECT_EQ(rig.world_board.type, BoardType::kDualCircles);
  EXPECT_DOUBLE_EQ(rig.world_board.gap_mm, 40.);
  rig.Save(dir / "rig.yaml");
  const Rig back = Rig::Load(dir / "rig.yaml");
  EXPECT_EQ(back.world_board.type, BoardType::kDualCircles);
  EXPECT_DOUBLE_EQ(back.world_board.gap_mm, 40.);
  // Not for the stereo views (a partly seen board cannot pair left and right views).
  std::string yaml = Yaml();
  const auto at = yaml.find("type: chessboard");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 16, "type: dual_circles");
  try {
    Rig::Parse(yaml, "rig.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("board.type"), std::string::npos) << e.what();
  }
}

// The discs' diameter of a circle board (optional; calibration corrects the centres
// for perspective with it), kept by Save; named errors for a chessboard or a diameter the
// spacing cannot hold.
TEST(Rig, CircleDiameter) {
  testing::TempDir dir;
  Rig rig = Rig::Parse(Yaml() +
                           "world_board: { type: circles_asymmetric, cols: 4, rows: 11, "
                           "square_mm: 20., circle_diameter_mm: 12. }\n",
                       "rig.yaml");
  EXPECT_DOUBLE_EQ(rig.world_board.circle_diameter_mm, 12.);
  EXPECT_DOUBLE_EQ(rig.board.circle_diameter_mm, 0.);  // not given: used as detected
  rig.Save(dir / "rig.yaml");
  EXPECT_DOUBLE_EQ(Rig::Load(dir / "rig.yaml").world_board.circle_diameter_mm, 12.);
  for (const auto& [board, want] :
       {std::pair{"{ type: chessboard, cols: 9, rows: 6, square_mm: 25., circle_diameter_mm: 5. }",
                  "a chessboard has no circles"},
        {"{ type: circles_asymmetric, cols: 4, rows: 11, square_mm: 20., circle_diameter_mm: 30. }",
         "below the circles' spacing"}}) {
    try {
      Rig::Parse(Yaml() + "world_board: " + board + "\n", "rig.yaml");
      FAIL() << "no error for " << board;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("world_board.circle_diameter_mm"), std::string::npos) << what;
      EXPECT_NE(what.find(want), std::string::npos) << what;
    }
  }
}

TEST(Rig, SaveRoundTrips) {
  testing::TempDir dir;
  Rig rig = Rig::Parse(Yaml() +
                           "world_board: { type: circles_asymmetric, cols: 4, rows: 11, "
                           "square_mm: 20. }\n",
                       "rig.yaml");
  rig.specimen.height_mm = 900.;
  rig.drift.alarm_mm = 0.75;
  rig.Save(dir / "rig.yaml");
  const std::string text = testing::ReadFile(dir / "rig.yaml");
  EXPECT_EQ(text.rfind("%YAML:1.0", 0), 0u);
  Rig back = Rig::Load(dir / "rig.yaml");
  EXPECT_EQ(back.cameras.size(), 4u);
  EXPECT_EQ(back.cameras[2].serial, "SIM-2");
  EXPECT_TRUE(back.world_board_given);
  EXPECT_EQ(back.world_board.type, BoardType::kCirclesAsymmetric);
  EXPECT_EQ(back.world_board.rows, 11);
  EXPECT_EQ(back.specimen.sections_mm, rig.specimen.sections_mm);
  EXPECT_EQ(back.specimen.roi_world.max, rig.specimen.roi_world.max);
  EXPECT_DOUBLE_EQ(*back.specimen.height_mm, 900.);
  EXPECT_DOUBLE_EQ(back.drift.alarm_mm, 0.75);
}

TEST(Rig, VirtualInstrumentsAreKeptAsWrittenAndRoundTrip) {
  testing::TempDir dir;
  Rig rig = Rig::Parse(Yaml() +
                           "gauges: [ \"SG1:150:90:hoop:10\", SG2:300:0:axial:20 ]\n"
                           "extensometers:\n  - \"E1:100:90:500:90\"\n",
                       "rig.yaml");
  ASSERT_EQ(rig.gauges, (std::vector<std::string>{"SG1:150:90:hoop:10", "SG2:300:0:axial:20"}));
  ASSERT_EQ(rig.extensometers, std::vector<std::string>{"E1:100:90:500:90"});
  rig.Save(dir / "rig.yaml");
  const Rig back = Rig::Load(dir / "rig.yaml");
  EXPECT_EQ(back.gauges, rig.gauges);
  EXPECT_EQ(back.extensometers, rig.extensometers);
  EXPECT_TRUE(Rig::Parse(Yaml(), "rig.yaml").gauges.empty());  // optional
  ExpectError(Yaml() + "gauges: 5\n", "gauges", "expected a list of strings");
}

TEST(RigErrors, MissingFile) {
  try {
    Rig::Load("/nonexistent/rig.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rig.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos);
  }
}

TEST(RigErrors, NotYaml) {
  try {
    Rig::Parse("%YAML:1.0\n---\ncameras: [ { id: cam0, \n  : : :\n", "rig.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rig.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("YAML"), std::string::npos);
  }
}

TEST(RigErrors, MissingKey) {
  ExpectError(Yaml(kCameras, ""), "board", "missing");
  ExpectError(Replace(Yaml(), "   square_mm: 25.0\n", ""), "board.square_mm", "missing");
}

TEST(RigErrors, WrongType) {
  ExpectError(Replace(Yaml(), "cols: 9", "cols: nine"), "board.cols", "expected an integer");
  ExpectError(Replace(Yaml(), "nominal_diameter_mm: 203.0", "nominal_diameter_mm: big"),
              "specimen.nominal_diameter_mm", "expected a number");
}

TEST(RigErrors, DuplicateCameraId) {
  ExpectError(Replace(Yaml(), "id: cam3", "id: cam1"), "cameras[3].id", "duplicate camera id");
}

TEST(RigErrors, DuplicateSerial) {
  ExpectError(Replace(Yaml(), "\"SIM-3\"", "\"SIM-0\""), "cameras[3].serial", "duplicate");
}

TEST(RigErrors, FewerThanTwoPairs) {
  const std::string two = R"(cameras:
   - { id: cam0, pair: A, side: left,  serial: "SIM-0" }
   - { id: cam1, pair: A, side: right, serial: "SIM-1" }
)";
  ExpectError(Yaml(two), "cameras", "at least 2 stereo pairs");
}

TEST(RigErrors, PairWithTwoLeftCameras) {
  ExpectError(Replace(Yaml(), "pair: A, side: right", "pair: A, side: left"), "cameras[1].side",
              "exactly one left and one right");
}

TEST(RigErrors, PairWithoutRightCamera) {
  std::string cams = std::string(kCameras) + "   - { id: cam4, pair: C, side: left }\n";
  ExpectError(Yaml(cams), "cameras", "pair 'C' has no right camera");
}

TEST(RigErrors, UnknownSide) {
  ExpectError(Replace(Yaml(), "side: left,  serial: \"SIM-2\"", "side: middle, serial: \"SIM-2\""),
              "cameras[2].side", "expected 'left' or 'right', got 'middle'");
}

TEST(RigErrors, UnknownBoardType) {
  ExpectError(Replace(Yaml(), "type: chessboard", "type: charuco"), "board.type",
              "expected 'chessboard', 'circles_asymmetric' or 'dual_circles', got 'charuco'");
}

TEST(RigErrors, BoardSizeNotPositive) {
  ExpectError(Replace(Yaml(), "rows: 6", "rows: 0"), "board.rows", "> 0");
  ExpectError(Replace(Yaml(), "square_mm: 25.0", "square_mm: -25.0"), "board.square_mm", "> 0");
}

TEST(RigErrors, SectionOutsideTheSpecimen) {
  ExpectError(Replace(Yaml(), "sections_mm: [ 150., 450. ]", "sections_mm: [ 150., 800. ]"),
              "specimen.sections_mm[1]", "outside specimen.roi_world");
  ExpectError(Replace(Yaml(), "sections_mm: [ 150., 450. ]", "sections_mm: [ -10., 450. ]"),
              "specimen.sections_mm[0]", "above the base plane");
  ExpectError(Replace(Yaml(), "sections_mm: [ 150., 450. ]",
                      "sections_mm: [ 150., 450. ]\n   height_mm: 400."),
              "specimen.sections_mm[1]", "above the specimen top");
  ExpectError(Replace(Yaml(), "sections_mm: [ 150., 450. ]", "sections_mm: [ ]"),
              "specimen.sections_mm", "non-empty list");
}

TEST(RigErrors, ZeroDirectionVector) {
  ExpectError(Replace(Yaml(), "up_world: [ 0., -1., 0. ]", "up_world: [ 0., 0., 0. ]"),
              "specimen.up_world", "non-zero");
  ExpectError(Replace(Yaml(), "axis_world: [ 1., 0., 0. ]", "axis_world: [ 0., 0., 0. ]"),
              "lasers.axis_world", "non-zero");
}

TEST(RigErrors, VectorOfWrongLength) {
  ExpectError(Replace(Yaml(), "base_point_world: [ 0., 0., 0. ]", "base_point_world: [ 0., 0. ]"),
              "specimen.base_point_world", "list of 3 numbers");
}

TEST(RigErrors, LaserAlongTheAxis) {
  ExpectError(Replace(Yaml(), "axis_world: [ 1., 0., 0. ]", "axis_world: [ 0., 1., 0. ]"),
              "lasers.axis_world", "across the specimen");
}

TEST(RigErrors, EmptyRoi) {
  ExpectError(Replace(Yaml(), "max: [ 250., 50., 350. ]", "max: [ -300., 50., 350. ]"),
              "specimen.roi_world", "min < max");
}

TEST(RigErrors, NonPositiveDiameter) {
  ExpectError(Replace(Yaml(), "nominal_diameter_mm: 203.0", "nominal_diameter_mm: 0"),
              "specimen.nominal_diameter_mm", "> 0");
}

// Malformed YAML that OpenCV's own parser hangs on, over-reads or recurses on (found by
// fuzzing): refused by the libyaml check first, naming the line.
void ExpectSyntaxError(const std::string& yaml, const std::string& where,
                       const std::string& expected) {
  try {
    Rig::Parse(yaml, "rig.yaml");
    ADD_FAILURE() << "no error for " << where;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("rig.yaml:" + where + ":", 0), 0u) << msg;
    EXPECT_NE(msg.find(expected), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

TEST(RigErrors, YamlThatHangsOpenCv) {
  ExpectSyntaxError("%YAML:1.0\n---\nunits: mm\n  baseline: 1.9e+02\n53e-0,orld\n  l_s: 60.\n", "4",
                    "not valid YAML");
}

TEST(RigErrors, TopLevelScalarThatHangsOpenCv) {
  ExpectSyntaxError("%YAML:1.0\n---------m--\n----8---\n  0.\n", "2", "a map of keys at the top");
}

TEST(RigErrors, EmptyKey) {
  ExpectSyntaxError("%YAML:1.0\n---\nunits: mm\n\"\": 10\n", "4", "key name");
}

TEST(RigErrors, DeepNesting) {
  ExpectSyntaxError("%YAML:1.0\n---\na: " + std::string(100, '[') + "\n", "3", "deeper");
}

// OpenCV's writer puts no space in "min:[" inside flow maps and escapes ' as \' (its own
// dialect): accepted.
TEST(Rig, AcceptsOpenCvsYamlDialect) {
  std::string yaml = Replace(Yaml(), "roi_world: { min: [", "roi_world: { min:[");
  yaml = Replace(yaml, "serial: \"SIM-0\"", "serial: \"SIM\\'0\"");
  EXPECT_EQ(Rig::Parse(yaml, "rig.yaml").cameras[0].serial, "SIM'0");
}

TEST(RigErrors, TopLevelNotAMap) {
  try {
    Rig::Parse("%YAML:1.0\n---\n- 1\n- 2\n", "rig.yaml");
    ADD_FAILURE() << "a list was accepted as a rig";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "rig.yaml:3: expected a map of keys at the top of the file");
  }
}

TEST(RigErrors, DriftAlarmMustBePositive) {
  EXPECT_DOUBLE_EQ(Rig::Parse(Yaml() + "drift: { alarm_mm: 2.5 }\n", "rig.yaml").drift.alarm_mm,
                   2.5);
  ExpectError(Yaml() + "drift: { alarm_mm: 0 }\n", "drift.alarm_mm", "expected a distance > 0 mm");
  ExpectError(Yaml() + "drift: { alarm_mm: near }\n", "drift.alarm_mm", "expected a number");
}

TEST(Rig, FrameRetentionIsReadKeptAndMustBePositive) {
  const std::string yaml = Replace(Yaml(), "acquisition:\n   interval_s: 60.\n",
                                   "acquisition:\n   interval_s: 1.\n   frame_retention_ms: 400\n");
  const Rig rig = Rig::Parse(yaml, "rig.yaml");
  ASSERT_TRUE(rig.acquisition.frame_retention_ms);
  EXPECT_EQ(*rig.acquisition.frame_retention_ms, 400);
  EXPECT_FALSE(Rig::Parse(Yaml(), "rig.yaml").acquisition.frame_retention_ms);
  testing::TempDir tmp;
  rig.Save(tmp / "rig.yaml");
  EXPECT_EQ(Rig::Load(tmp / "rig.yaml").acquisition.frame_retention_ms, 400);
  ExpectError(Replace(yaml, "frame_retention_ms: 400", "frame_retention_ms: 0"),
              "acquisition.frame_retention_ms", "expected a time > 0 ms");
}

TEST(RigErrors, AcquisitionNotAMap) {
  ExpectError(Replace(Yaml(), "acquisition:\n   interval_s: 60.\n", "acquisition: 5\n"),
              "acquisition", "expected a map");
}

}  // namespace
}  // namespace tubescope
