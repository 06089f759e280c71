// Extra IPv4 addresses on the loopback interface for fake GigE Vision cameras (each fake
// camera needs an address of its own: they all listen on GVCP port 3956). Addresses missing
// from `lo` are added (`ip addr add A/8 dev lo`, needs root) and removed again on destruction.
#pragma once

#include <string>
#include <vector>

namespace tubescope {

class LoopbackAddresses {
 public:
  explicit LoopbackAddresses(const std::vector<std::string>& addresses);
  ~LoopbackAddresses();
  LoopbackAddresses(const LoopbackAddresses&) = delete;
  LoopbackAddresses& operator=(const LoopbackAddresses&) = delete;
  // Empty, or why an address could not be added (one line).
  const std::string& error() const { return error_; }

 private:
  std::vector<std::string> added_;
  std::string error_;
};

// 127.0.0.(index + 1): the address of the index-th fake camera.
std::string FakeCameraAddress(int camera_index);

}  // namespace tubescope
