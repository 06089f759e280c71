// Shared test main: fixed random seeds so that every run sees the same data.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/util/log.h"
#include "core/util/memory.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  tubescope::KeepFreedMemoryForReuse();  // as the tubescope command does
  std::srand(20261214);
  ::testing::GTEST_FLAG(random_seed) = 20261214;
  tubescope::log::SetLevel(std::getenv("TUBESCOPE_TEST_LOG") ? tubescope::log::Level::kDebug
                                                             : tubescope::log::Level::kWarn);
  return RUN_ALL_TESTS();
}
