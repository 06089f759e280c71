#include "acquisition/live/host_interfaces.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>

namespace tubescope {
namespace {

std::optional<std::uint32_t> Parse(const std::string& dotted) {
  in_addr a{};
  if (inet_pton(AF_INET, dotted.c_str(), &a) != 1) return std::nullopt;
  return ntohl(a.s_addr);
}

std::string Dotted(std::uint32_t host_order) {
  in_addr a{};
  a.s_addr = htonl(host_order);
  char buf[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &a, buf, sizeof buf);
  return buf;
}

}  // namespace

std::vector<HostAddress> HostIpv4Addresses() {
  std::vector<HostAddress> out;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return out;
  for (const ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET || !(i->ifa_flags & IFF_UP)) continue;
    HostAddress h;
    h.interface_name = i->ifa_name ? i->ifa_name : "";
    h.address = ntohl(reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr.s_addr);
    if (i->ifa_netmask) {
      h.netmask = ntohl(reinterpret_cast<const sockaddr_in*>(i->ifa_netmask)->sin_addr.s_addr);
    }
    out.push_back(h);
  }
  freeifaddrs(list);
  return out;
}

std::optional<std::string> HostAddressFor(const std::string& device_ip,
                                          const std::vector<HostAddress>& host) {
  const auto device = Parse(device_ip);
  if (!device) return std::nullopt;
  for (const HostAddress& h : host) {
    if (h.address == *device) return Dotted(h.address);
  }
  for (const HostAddress& h : host) {
    if (h.netmask != 0 && (h.address & h.netmask) == (*device & h.netmask)) {
      return Dotted(h.address);
    }
  }
  return std::nullopt;
}

}  // namespace tubescope
