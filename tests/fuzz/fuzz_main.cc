// The libFuzzer entry point of one target (TUBESCOPE_FUZZ_TARGET, e.g. "pcd"); scripts/fuzz
// builds one binary per target with clang's -fsanitize=fuzzer,address,undefined.
#include <cstdio>
#include <cstdlib>

#include "tests/fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const tubescope::fuzz::NamedTarget* target = [] {
    const auto* t = tubescope::fuzz::FindTarget(TUBESCOPE_FUZZ_TARGET);
    if (!t) {
      std::fprintf(stderr, "no fuzz target %s\n", TUBESCOPE_FUZZ_TARGET);
      std::abort();
    }
    return t;
  }();
  target->run(data, size);
  return 0;
}
