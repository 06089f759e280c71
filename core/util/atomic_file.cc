#include "core/util/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/util/error.h"

namespace tubescope {
namespace fs = std::filesystem;

void WriteAtomically(const fs::path& file, const std::function<void(const fs::path&)>& write) {
  std::error_code ec;
  // A bare file name ("out.csv") is in the working folder: nothing to create.
  if (!file.parent_path().empty()) fs::create_directories(file.parent_path(), ec);
  if (ec) throw Error(file.parent_path().string() + ": cannot create folder: " + ec.message());
  const fs::path tmp =
      file.parent_path() / ("." + file.stem().string() + ".tmp" + file.extension().string());
  try {
    write(tmp);
    const int fd = ::open(tmp.c_str(), O_RDONLY);
    if (fd < 0 || ::fsync(fd) != 0) {
      if (fd >= 0) ::close(fd);
      throw Error(file.string() + ": cannot flush the temporary file " + tmp.string());
    }
    ::close(fd);
    fs::rename(tmp, file, ec);
    if (ec) throw Error(file.string() + ": cannot rename the temporary file: " + ec.message());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

std::string WriteFailure(const fs::path& file) {
  const int e = errno;
  return file.string() + ": cannot write (" +
         (e != 0 ? std::string(std::strerror(e)) : std::string("the disk refused the data")) +
         "; free space and run again: nothing written before is lost)";
}

void WriteTextAtomically(const fs::path& file, const std::string& text) {
  WriteAtomically(file, [&](const fs::path& tmp) {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw Error(WriteFailure(file));
  });
}

}  // namespace tubescope
