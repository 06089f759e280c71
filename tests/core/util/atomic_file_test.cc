// Atomic writes: a bare file name lands in the working folder (as `export --csv out.csv` gives
// it), a missing folder is created, and a second write replaces the first.
#include <gtest/gtest.h>

#include "core/util/atomic_file.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

TEST(AtomicFile, BareNameGoesToTheWorkingFolderAndFoldersAreCreated) {
  testing::TempDir tmp;
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(tmp.path());
  WriteTextAtomically("bare.csv", "a\n");
  WriteTextAtomically("bare.csv", "b\n");
  std::filesystem::current_path(cwd);
  EXPECT_EQ(testing::ReadFile(tmp / "bare.csv"), "b\n");
  WriteTextAtomically(tmp / "new" / "deeper" / "x.txt", "x");
  EXPECT_EQ(testing::ReadFile(tmp / "new" / "deeper" / "x.txt"), "x");
}

}  // namespace
}  // namespace tubescope
