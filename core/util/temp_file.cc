#include "core/util/temp_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/util/error.h"

namespace tubescope {
namespace fs = std::filesystem;

TempFile::TempFile(const std::string& stem) {
  std::string pattern = (fs::temp_directory_path() / (stem + "-XXXXXX")).string();
  const int fd = mkstemp(pattern.data());
  if (fd < 0) throw Error("cannot create a temporary file: " + std::string(std::strerror(errno)));
  close(fd);
  path_ = pattern;
}

TempFile::~TempFile() {
  std::error_code ec;
  fs::remove(path_, ec);
}

std::string TempFile::Read() const {
  std::ifstream in(path_);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace tubescope
