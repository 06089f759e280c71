// A content fingerprint of a file or string: FNV-1a 64 as 16 hex digits. It tells whether
// two files hold the same bytes (e.g. which calibration.yaml a run used); it is not a
// cryptographic hash.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace tubescope {

std::uint64_t Fnv1a64(std::string_view bytes, std::uint64_t hash = 1469598103934665603ull);
std::string Hex64(std::uint64_t value);
// Throws InputError naming the file when it cannot be read.
std::string FileChecksum(const std::filesystem::path& file);

}  // namespace tubescope
