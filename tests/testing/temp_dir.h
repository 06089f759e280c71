// Test helpers: a temporary folder removed at the end of the test, file checksums,
// copying a tree, running the tubescope binary.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace tubescope::testing {

class TempDir {
 public:
  TempDir();  // under $TMPDIR, named after the running test
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// Relative path -> FNV-1a 64 checksum + size, for every file under `root`, skipping `skip`
// (relative top-level folder name, e.g. "results").
std::map<std::string, std::string> ChecksumTree(const std::filesystem::path& root,
                                                const std::string& skip = "");

void CopyTree(const std::filesystem::path& from, const std::filesystem::path& to);
// chmod a-w (or u+w back) on every file and folder under root.
void SetTreeWritable(const std::filesystem::path& root, bool writable);

void WriteFile(const std::filesystem::path& file, const std::string& text);
std::string ReadFile(const std::filesystem::path& file);

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs the tubescope binary with these arguments (no shell).
CommandResult RunTubescope(const std::vector<std::string>& args);
CommandResult RunCommand(const std::vector<std::string>& argv);

}  // namespace tubescope::testing
