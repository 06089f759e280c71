// Which of this host's IPv4 addresses reaches a GigE Vision camera. Aravis' discovery asks on
// every interface and keeps whichever answer it read last, so a camera that answers through two
// interfaces (a fake camera on loopback also answers the broadcast sent from eth0) can be opened
// on the wrong one: its stream then goes to an address the stream thread does not listen on,
// and every shot times out. Opening each camera on the interface whose subnet holds it removes
// the race (aravis_camera.cc).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tubescope {

struct HostAddress {
  std::string interface_name;  // e.g. "eth0", "lo"
  std::uint32_t address = 0;   // host byte order
  std::uint32_t netmask = 0;
};

// This host's IPv4 addresses, in getifaddrs' order (interfaces that are up only).
std::vector<HostAddress> HostIpv4Addresses();

// The dotted address of `device_ip` itself when it is one of the host's (a camera served on
// this host, e.g. a fake camera on 127.0.0.x); otherwise of the first host address whose subnet
// holds `device_ip`; nullopt when none does or `device_ip` is not a dotted IPv4 address.
std::optional<std::string> HostAddressFor(const std::string& device_ip,
                                          const std::vector<HostAddress>& host);

}  // namespace tubescope
