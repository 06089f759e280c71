// The parsers of every input file against damaged and hostile input: every seed (tests/data,
// tests/fuzz/seeds) and every input that once broke a parser (tests/fuzz/regressions/<target>/,
// found by scripts/fuzz) goes through its fuzz target; hand-written cases check that the
// refusals name the file and what was expected. Built with ASan + UBSan in CI
// (TUBESCOPE_SANITIZE, scripts/test).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "analysis/cloud/cloud_io.h"
#include "analysis/surface/surface_mesh.h"
#include "calibration/image_io.h"
#include "core/database/database.h"
#include "core/util/error.h"
#include "registration/pcf.h"
#include "tests/fuzz/fuzz_targets.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

const fs::path kFuzzDir = fs::path(TUBESCOPE_TEST_DATA_DIR).parent_path() / "fuzz";

bool Matches(const std::string& name, const std::string& patterns) {
  std::istringstream in(patterns);
  for (std::string p; in >> p;) {
    if (p.rfind("*", 0) == 0
            ? name.size() >= p.size() - 1 &&
                  name.compare(name.size() - (p.size() - 1), p.size() - 1, p.substr(1)) == 0
            : name == p) {
      return true;
    }
  }
  return false;
}

std::vector<fs::path> Inputs(const fuzz::NamedTarget& t) {
  std::vector<fs::path> out;
  for (const fs::path& root : {fs::path(TUBESCOPE_TEST_DATA_DIR), kFuzzDir / "seeds"}) {
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      if (e.is_regular_file() && Matches(e.path().filename().string(), t.seeds)) {
        out.push_back(e.path());
      }
    }
  }
  const fs::path regressions = kFuzzDir / "regressions" / t.name;
  if (fs::is_directory(regressions)) {
    for (const auto& e : fs::directory_iterator(regressions)) out.push_back(e.path());
  }
  return out;
}

std::string Bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class FuzzInputs : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzInputs, EverySeedAndRegressionParsesOrIsRefusedCleanly) {
  const fuzz::NamedTarget* t = fuzz::FindTarget(GetParam());
  ASSERT_NE(t, nullptr);
  const std::vector<fs::path> inputs = Inputs(*t);
  EXPECT_FALSE(inputs.empty()) << "no seed for " << t->name;
  for (const fs::path& f : inputs) {
    SCOPED_TRACE(f.string());
    const std::string b = Bytes(f);
    t->run(reinterpret_cast<const std::uint8_t*>(b.data()), b.size());
  }
  std::printf("%s: %zu inputs\n", t->name, inputs.size());
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzInputs,
                         ::testing::Values("rig", "calibration", "index_csv", "laser_csv", "pcf",
                                           "ply_mesh", "ply_cloud", "pcd", "image", "database",
                                           "controller_log"),
                         [](const auto& p) { return p.param; });

// The refusal of `parse` on a file holding `text`, as the user sees it.
template <typename F>
std::string Refusal(const fs::path& file, const std::string& text, F&& parse) {
  std::ofstream(file, std::ios::binary) << text;
  try {
    parse(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

const char* kPcdHeader =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

TEST(CloudFiles, PcdHeadersThatLieAreRefusedBeforePclReadsThem) {
  testing::TempDir dir;
  const fs::path f = dir / "scan.pcd";
  auto read = [](const fs::path& p) { ReadCloudFile(p); };
  EXPECT_NE(Refusal(f, "", read).find("without a DATA line"), std::string::npos)
      << Refusal(f, "", read);
  std::string e =
      Refusal(f,
              std::string(kPcdHeader) + "WIDTH 1000000\nHEIGHT 1\nPOINTS 1000000\nDATA binary\n" +
                  std::string(120, '\0'),
              read);
  EXPECT_NE(e.find("needs 12000000 bytes, the file has 120"), std::string::npos) << e;
  EXPECT_NE(e.find("scan.pcd"), std::string::npos) << e;
  e = Refusal(f,
              std::string(kPcdHeader) + "WIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA binary_compressed\n" +
                  std::string("\x10\0\0\0\x78\0\0\0", 8),
              read);
  EXPECT_NE(e.find("16 compressed bytes announced, 0 in the file"), std::string::npos) << e;
  e = Refusal(f, std::string(kPcdHeader) + "WIDTH 3\nHEIGHT 2\nPOINTS 5\nDATA ascii\n", read);
  EXPECT_NE(e.find("key 'POINTS'"), std::string::npos) << e;
  e = Refusal(f, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n0 0 0\n",
              read);
  EXPECT_NE(e.find("key 'SIZE': expected 3 entries"), std::string::npos) << e;
  e = Refusal(f, std::string(kPcdHeader) + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n1 2\n",
              read);
  EXPECT_NE(e.find(":12: expected 3 values"), std::string::npos) << e;
  // A good one still reads.
  std::ofstream(f) << kPcdHeader << "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
  EXPECT_EQ(ReadCloudFile(f).points.size(), 2u);
}

TEST(CloudFiles, PlyCountsBeyondTheFileAreRefused) {
  testing::TempDir dir;
  const fs::path f = dir / "scan.ply";
  auto read = [](const fs::path& p) { ReadCloudFile(p); };
  std::string e = Refusal(f,
                          "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\n"
                          "property float x\nproperty float y\nproperty float z\nend_header\n",
                          read);
  EXPECT_NE(e.find("element NAME COUNT"), std::string::npos) << e;
  e = Refusal(f,
              "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n"
              "property float y\nproperty float z\nend_header\n" +
                  std::string(100, '\0'),
              read);
  EXPECT_NE(e.find("need at least 12000 bytes, the file has 100"), std::string::npos) << e;
  e = Refusal(f, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n", read);
  EXPECT_NE(e.find("expected vertex properties x, y, z"), std::string::npos) << e;
  // Our own mesh reader: counts against the bytes after the header.
  e = Refusal(f,
              "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\n"
              "property float x\nproperty float y\nproperty float z\nproperty float deviation\n"
              "element face 1\nproperty list uchar int vertex_indices\nend_header\n",
              [](const fs::path& p) { LoadPly(p); });
  EXPECT_NE(e.find("promises 2000000000 vertices"), std::string::npos) << e;
}

TEST(Images, AHeaderClaimingAHugeImageIsRefusedBeforeDecoding) {
  testing::TempDir dir;
  const fs::path f = dir / "cam0.png";
  // PNG signature + IHDR of 100000 x 100000, 8-bit grey, then nothing.
  const unsigned char png[] = {0x89, 'P',  'N', 'G', '\r', '\n', 0x1a, '\n', 0,    0,    0,
                               13,   'I',  'H', 'D', 'R',  0x00, 0x01, 0x86, 0xa0, 0x00, 0x01,
                               0x86, 0xa0, 8,   0,   0,    0,    0,    0,    0,    0,    0};
  const std::string e = Refusal(f, std::string(reinterpret_cast<const char*>(png), sizeof png),
                                [](const fs::path& p) { ReadImage(p, 0); });
  EXPECT_NE(e.find("states 100000 x 100000 pixels"), std::string::npos) << e;
  EXPECT_NE(e.find("cam0.png"), std::string::npos) << e;
  const std::string junk =
      Refusal(f, "not an image at all", [](const fs::path& p) { ReadImage(p, 0); });
  EXPECT_NE(junk.find("not a PNG, JPEG or PNM"), std::string::npos) << junk;
}

TEST(Pcf, AFileWithoutComponentsSaysSoOnce) {
  testing::TempDir dir;
  std::string text = "UNITS-BORE MM\nUNITS-CO-ORDS MM\n";
  for (int i = 0; i < 300; ++i) text += "WIDGET\n    END-POINT 0 0 0 100\n";
  const std::string e = Refusal(dir / "line.pcf", text, [](const fs::path& p) { ReadPcf(p); });
  EXPECT_NE(e.find("no piping component"), std::string::npos) << e;
  EXPECT_NE(e.find("WIDGET x300"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  const std::string huge =
      Refusal(dir / "big.pcf", "PIPE\n    END-POINT 0 0 0 100\n    END-POINT 1e12 0 0 100\n",
              [](const fs::path& p) { ReadPcf(p); });
  EXPECT_NE(huge.find(":3: END-POINT: expected a finite number within 1e9"), std::string::npos)
      << huge;
}

TEST(DatabaseFiles, ADamagedDatabaseIsAnErrorNamingIt) {
  testing::TempDir dir;
  const fs::path f = dir / "tubescope.db";
  std::ofstream(f) << std::string(4096, 'x');
  try {
    Database::Open(f);
    FAIL() << "opened";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("tubescope.db"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("damaged or not a TubeScope database"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tubescope
