// A strict syntax check of a YAML text with libyaml (the reference parser, fuzzed by
// OSS-Fuzz) before OpenCV's FileStorage sees it: OpenCV 4.6's YAML parser hangs forever on some
// malformed inputs, over-reads on an empty key and recurses without limit (all found by
// fuzzing rig.yaml and calibration.yaml, or reported upstream). OpenCV's own dialect (the
// "%YAML:1.0" header, "key:[" in flow maps, "\'" in quoted strings) is accepted.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace tubescope {

// Throws InputError "<file>:<line>: <problem>" for text that is not YAML, is not one document
// with a map at the top, nests deeper than 32 levels, has an empty mapping key, or uses
// anchors/aliases (FileStorage has none).
void CheckYamlSyntax(const std::string& text, const std::filesystem::path& file);

// Reads a YAML file (at most `max_bytes`) and checks it; returns its text.
std::string ReadCheckedYaml(const std::filesystem::path& file,
                            std::uintmax_t max_bytes = 16u << 20);

}  // namespace tubescope
