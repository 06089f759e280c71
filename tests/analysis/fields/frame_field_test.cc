// The per-frame field file: every column and the seeds round-trip exactly, a value not measured
// stays NaN, the stagger shifts applied are kept, and a file of another kind is refused naming the
// file.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "analysis/fields/frame_field.h"
#include "core/util/error.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

FrameField Example() {
  FrameField f;
  f.frame = 7;
  f.reference_frame = 2;
  f.cameras = {{"cam0", 10, 2, 0.97}, {"cam1", 9, 3, 0.95}};
  f.shifts = std::vector<AppliedShift>{{"B", 3.25, -2.375, 5, 3}};
  for (int i = 0; i < 12; ++i) {
    FieldPoint p;
    p.id = i;
    p.pair = i % 2;
    double v = 0.1 * i;
    for (const FieldColumn& c : FieldColumns()) p.*c.member = (v += 1.25);
    p.seed_left = {0.5 * i, -0.25, 1e-3, 2e-3, 3e-3, 4e-3};
    p.seed_right = {-1.5, 0.75 * i, 5e-3, 6e-3, 7e-3, 8e-3};
    if (i == 3) p.e_hoop = p.x = std::nan("");
    f.points.push_back(p);
  }
  return f;
}

TEST(FieldFile, RoundTripsEveryColumnAndTheSeeds) {
  testing::TempDir dir;
  const FrameField f = Example();
  WriteFieldFile(dir / "fields" / "000007.field", f);
  const FrameField g = ReadFieldFile(dir / "fields" / "000007.field");
  EXPECT_EQ(g.frame, 7);
  EXPECT_EQ(g.reference_frame, 2);
  ASSERT_EQ(g.cameras.size(), 2u);
  EXPECT_EQ(g.cameras[1].camera, "cam1");
  EXPECT_EQ(g.cameras[1].lost, 3);
  ASSERT_TRUE(g.shifts.has_value());
  ASSERT_EQ(g.shifts->size(), 1u);
  EXPECT_EQ((*g.shifts)[0].pair, "B");
  EXPECT_EQ((*g.shifts)[0].x_mm, 3.25);
  EXPECT_EQ((*g.shifts)[0].z_mm, -2.375);
  EXPECT_EQ((*g.shifts)[0].since_frame, 5);
  EXPECT_EQ((*g.shifts)[0].frames, 3);
  ASSERT_EQ(g.points.size(), f.points.size());
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    EXPECT_EQ(g.points[i].id, f.points[i].id);
    EXPECT_EQ(g.points[i].pair, f.points[i].pair);
    for (const FieldColumn& c : FieldColumns()) {
      const double a = f.points[i].*c.member, b = g.points[i].*c.member;
      if (std::isnan(a)) {
        EXPECT_TRUE(std::isnan(b)) << c.name;
      } else {
        EXPECT_EQ(a, b) << c.name;
      }
    }
    EXPECT_EQ(g.points[i].seed_left.u, f.points[i].seed_left.u);
    EXPECT_EQ(g.points[i].seed_right.v, f.points[i].seed_right.v);
    EXPECT_EQ(g.points[i].seed_right.vy, f.points[i].seed_right.vy);
  }
  EXPECT_FALSE(g.points[3].followed());
  EXPECT_FALSE(g.points[3].has_strain());
  EXPECT_EQ(g.followed(), 11);
}

// A file of the first layout (no sigma_e1 / sigma_e2, no link columns, no reference updates)
// reads as tracked against the reference: those values NaN, the rest as written.
TEST(FieldFile, ReadsTheFirstLayoutWithTheLaterColumnsNaN) {
  testing::TempDir dir;
  const FrameField f = Example();
  std::vector<std::string> names{"point", "pair"};
  for (const FieldColumn& c : FieldColumns()) {
    if (!c.since_v14) names.emplace_back(c.name);
  }
  for (const char* cam : {"left", "right"}) {
    for (const char* w : {"u", "v", "ux", "uy", "vx", "vy"}) {
      names.push_back(std::string("seed_") + cam + "_" + w);
    }
  }
  const auto file = dir / "old.field";
  {
    std::ofstream out(file, std::ios::binary);
    out << "tubescope-field 1\n"
        << nlohmann::json{{"frame", 7},
                          {"reference_frame", 2},
                          {"points", f.points.size()},
                          {"columns", names}}
               .dump()
        << "\n";
    for (const FieldPoint& p : f.points) {
      std::vector<double> row{static_cast<double>(p.id), static_cast<double>(p.pair)};
      for (const FieldColumn& c : FieldColumns()) {
        if (!c.since_v14) row.push_back(p.*c.member);
      }
      for (const SubsetWarp* w : {&p.seed_left, &p.seed_right}) {
        for (double v : {w->u, w->v, w->ux, w->uy, w->vx, w->vy}) row.push_back(v);
      }
      out.write(reinterpret_cast<const char*>(row.data()),
                static_cast<std::streamsize>(row.size() * sizeof(double)));
    }
  }
  const FrameField g = ReadFieldFile(file);
  ASSERT_EQ(g.points.size(), f.points.size());
  EXPECT_EQ(g.reference_updates, 0);
  EXPECT_FALSE(g.shifts.has_value());  // each frame's own estimates were applied
  EXPECT_EQ(g.points[5].e_axial, f.points[5].e_axial);
  EXPECT_EQ(g.points[5].seed_right.vy, f.points[5].seed_right.vy);
  EXPECT_TRUE(std::isnan(g.points[5].sigma_e1));
  EXPECT_TRUE(std::isnan(g.points[5].link_left.anchor_x_px));
}

TEST(FieldFile, RefusesAnotherFileNamingIt) {
  testing::TempDir dir;
  const auto file = dir / "x.field";
  std::ofstream(file) << "ply\nformat ascii 1.0\n";
  try {
    ReadFieldFile(file);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.field"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tubescope-field 1"), std::string::npos) << e.what();
  }
  // A truncated file: fewer points than its header says.
  WriteFieldFile(file, Example());
  const std::string text = testing::ReadFile(file);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << text.substr(0, text.size() - 100);
  EXPECT_THROW(ReadFieldFile(file), InputError);
}

}  // namespace
}  // namespace tubescope
