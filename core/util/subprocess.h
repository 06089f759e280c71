// Running external programs (ffmpeg for animations, chromium in tests) without a shell.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace tubescope {

// Full path of `program` found on $PATH (or `program` itself when it contains a '/' and is
// executable); nullopt when there is none.
std::optional<std::filesystem::path> FindOnPath(const std::string& program);

// Runs argv[0] (looked up on $PATH) with stdin from /dev/null and stdout / stderr into the
// given files (empty path = /dev/null), waits, and returns the exit status (128 + signal
// when killed). Throws Error naming the program when it cannot be started.
int RunProgram(const std::vector<std::string>& argv, const std::filesystem::path& stdout_file = {},
               const std::filesystem::path& stderr_file = {});

// RunProgram with stdout and stderr read back (through temporary files, removed after).
struct ProgramResult {
  int exit_code = 0;
  std::string out, err;
};
ProgramResult RunProgramCaptured(const std::vector<std::string>& argv);

}  // namespace tubescope
