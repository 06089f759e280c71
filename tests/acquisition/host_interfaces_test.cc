// Which host address a camera is opened on: the camera's own address when it is served on this
// host (fake cameras on 127.0.0.x), otherwise the address whose subnet holds it. The case that
// made CI flake: a fake camera at 127.0.0.1 also answers the discovery broadcast sent from
// eth0 (192.0.2.2/24), and Aravis kept that answer, so the stream went to eth0's address.
#include <gtest/gtest.h>

#include <arpa/inet.h>

#include "acquisition/live/host_interfaces.h"

namespace tubescope {
namespace {

HostAddress Host(const char* name, const char* address, const char* netmask) {
  in_addr a{}, m{};
  inet_pton(AF_INET, address, &a);
  inet_pton(AF_INET, netmask, &m);
  return {name, ntohl(a.s_addr), ntohl(m.s_addr)};
}

TEST(HostInterfaces, ACameraIsOpenedOnTheAddressWhoseSubnetHoldsIt) {
  // eth0 first, as getifaddrs lists it on the CI machine's kind.
  const std::vector<HostAddress> host = {
      Host("eth0", "192.0.2.2", "255.255.255.0"), Host("lo", "127.0.0.1", "255.0.0.0"),
      Host("lo", "127.0.0.2", "255.0.0.0"), Host("lo", "127.0.0.3", "255.0.0.0"),
      Host("eth1", "169.254.10.1", "255.255.0.0")};
  EXPECT_EQ(HostAddressFor("127.0.0.1", host), "127.0.0.1");
  EXPECT_EQ(HostAddressFor("127.0.0.3", host), "127.0.0.3");  // its own, not lo's first
  EXPECT_EQ(HostAddressFor("127.0.0.9", host), "127.0.0.1");  // on lo's subnet
  EXPECT_EQ(HostAddressFor("192.0.2.77", host), "192.0.2.2");
  EXPECT_EQ(HostAddressFor("169.254.3.4", host), "169.254.10.1");  // a link-local camera NIC
  EXPECT_EQ(HostAddressFor("10.1.2.3", host), std::nullopt);       // routed: Aravis decides
  EXPECT_EQ(HostAddressFor("", host), std::nullopt);
  EXPECT_EQ(HostAddressFor("not-an-address", host), std::nullopt);
}

TEST(HostInterfaces, ThisHostListsItsLoopbackAddress) {
  const std::vector<HostAddress> host = HostIpv4Addresses();
  EXPECT_EQ(HostAddressFor("127.0.0.1", host), "127.0.0.1");
  bool lo = false;
  for (const HostAddress& h : host) lo = lo || h.interface_name == "lo";
  EXPECT_TRUE(lo);
}

}  // namespace
}  // namespace tubescope
