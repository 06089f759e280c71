// One function per parser of a record's (and a command's) input files, fed arbitrary bytes:
// the libFuzzer harnesses (tests/fuzz/fuzz_main.cc, built by scripts/fuzz) call them, and
// tubescope_input_tests replays every seed and every crash the fuzzers found
// (tests/fuzz/regressions/<target>/) through them. A target returns normally when the parser
// accepted the input or refused it with tubescope::Error (the one-line error the user sees);
// anything else (a crash, another exception, a sanitizer report) is a bug.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tubescope::fuzz {

using Target = void (*)(const std::uint8_t* data, std::size_t size);

struct NamedTarget {
  const char* name;   // also the folder of its corpus and regressions
  const char* seeds;  // file name patterns of its seeds under tests/data (and ../shared/data)
  Target run;
};

// rig, calibration, index_csv, laser_csv, pcf, ply_mesh, ply_cloud, pcd, image, database
const std::vector<NamedTarget>& Targets();
const NamedTarget* FindTarget(const std::string& name);

}  // namespace tubescope::fuzz
