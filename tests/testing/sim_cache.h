// Simulated records shared by the test processes of one build: gtest_discover_tests runs
// every test in its own process, and rendering a record takes seconds per image, so a record
// is rendered once per build into <build>/test-cache/<name>-<key> (under a lock, renamed into
// place when complete) and copied by the tests that need it. The key is the simulator's own
// inputs: every parameter of the config and the bytes of the libraries that render it.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "acquisition/sim/sim_config.h"

namespace tubescope::testing {

// The record folder (its truth beside it as <record>.truth). Never modify it: copy it
// (CopyTree) first.
std::filesystem::path CachedSimRecord(const std::string& name, const sim::SimConfig& config);

// A folder made once by `make` (called with an empty folder to fill) and shared the same way,
// under <build>/test-cache/<name>-<key>; e.g. a processed record, keyed on the record and the
// binary that processed it. Never modify it: copy it first.
std::filesystem::path CachedFolder(const std::string& name, const std::string& key,
                                   const std::function<void(const std::filesystem::path&)>& make);

// The default preset's first 3 frames (pair B shifted from frame 1, no calibration views),
// shared by the process, fault, bad-input and live tests: its configuration (for the truth)
// and the cached record's folder.
sim::SimConfig ThreeFrameConfig();
std::filesystem::path ThreeFrameRecord();
// ThreeFrameRecord() copied to `dest` with the simulator's exact calibration in
// results/calibration.yaml, ready to process.
void CopyThreeFrameRecordCalibrated(const std::filesystem::path& dest);

// The default preset's first 6 frames (pair B shifted from frame 3, no calibration
// views), for the cluster tests, and a copy with the exact calibration.
sim::SimConfig SixFrameConfig();
std::filesystem::path SixFrameRecord();
void CopySixFrameRecordCalibrated(const std::filesystem::path& dest);

// The "buckling" preset's 12 frames (no bulge before cycle 4; no calibration views),
// shared by the cycles and live tests, and a copy with the exact calibration.
sim::SimConfig BucklingConfig();
std::filesystem::path BucklingRecord();
void CopyBucklingRecordCalibrated(const std::filesystem::path& dest);

// The "flaking" preset's first 5 frames with the paint at the bulge flaking fast (0.15 a frame,
// so matches against frame 0 fail there from frame 3 on; no calibration views), and a copy with
// the exact calibration.
sim::SimConfig FlakingConfig();
void CopyFlakingRecordCalibrated(const std::filesystem::path& dest);

}  // namespace tubescope::testing
