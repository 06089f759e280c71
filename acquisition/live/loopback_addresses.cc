#include "acquisition/live/loopback_addresses.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/core.h>

#include "core/util/subprocess.h"

namespace tubescope {
namespace fs = std::filesystem;
namespace {

std::string Slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

}  // namespace

std::string FakeCameraAddress(int i) { return fmt::format("127.0.0.{}", i + 1); }

LoopbackAddresses::LoopbackAddresses(const std::vector<std::string>& addresses) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("tubescope-lo-{}", ::getpid());
  fs::create_directories(dir);
  RunProgram({"ip", "-4", "addr", "show", "dev", "lo"}, dir / "ip.txt");
  const std::string present = Slurp(dir / "ip.txt");
  for (const std::string& a : addresses) {
    if (present.find("inet " + a + "/") != std::string::npos) continue;
    const int rc = RunProgram({"ip", "addr", "add", a + "/8", "dev", "lo"}, {}, dir / "err.txt");
    if (rc != 0) {
      error_ = "cannot add " + a + " to lo (needs root, or run `sudo ip addr add " + a +
               "/8 dev lo` first): " + Slurp(dir / "err.txt");
      break;
    }
    added_.push_back(a);
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
}

LoopbackAddresses::~LoopbackAddresses() {
  for (const std::string& a : added_) RunProgram({"ip", "addr", "del", a + "/8", "dev", "lo"});
}

}  // namespace tubescope
