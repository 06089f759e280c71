#include "core/util/checksum.h"

#include <fmt/core.h>

#include <fstream>

#include "core/util/error.h"

namespace tubescope {

std::uint64_t Fnv1a64(std::string_view bytes, std::uint64_t hash) {
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  return hash;
}

std::string Hex64(std::uint64_t value) { return fmt::format("{:016x}", value); }

std::string FileChecksum(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot be read");
  std::uint64_t hash = Fnv1a64({});
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    hash = Fnv1a64(std::string_view(buf, static_cast<std::size_t>(in.gcount())), hash);
  }
  return Hex64(hash);
}

}  // namespace tubescope
