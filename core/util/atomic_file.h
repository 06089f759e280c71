// Atomic file writes: the content goes to a temporary name in the same folder, is flushed to
// disk (fsync) and renamed over the target, so a reader (or a killed run) never sees half a
// file.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace tubescope {

// `write` is called with the temporary path (same extension as `file`, so encoders chosen by
// extension still work). Creates the parent folder. Throws Error naming `file` on failure.
void WriteAtomically(const std::filesystem::path& file,
                     const std::function<void(const std::filesystem::path&)>& write);
void WriteTextAtomically(const std::filesystem::path& file, const std::string& text);

// "<file>: cannot write (<what the system said, e.g. No space left on device>)", for a failed
// write of `file`; call right after the failing stream operation (it reads errno).
std::string WriteFailure(const std::filesystem::path& file);

}  // namespace tubescope
