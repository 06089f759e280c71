#pragma once

#include <string>

namespace tubescope {
// "0.1.0" and "0.1.0 (git 1a2b3c4d5e)"; stored with every run.
std::string VersionNumber();
std::string SoftwareVersion();
}  // namespace tubescope
