// A fresh empty file in the system's temporary folder, removed when it goes out of scope
// (captured program output, a merge's snapshot of a shard).
#pragma once

#include <filesystem>
#include <string>

namespace tubescope {

class TempFile {
 public:
  // Throws Error when none can be created; `stem` goes into its name (for a person reading
  // /tmp), e.g. "tubescope-merge-XXXXXX".
  explicit TempFile(const std::string& stem = "tubescope");
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string Read() const;  // the whole content

 private:
  std::filesystem::path path_;
};

}  // namespace tubescope
