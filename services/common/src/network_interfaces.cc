#include "tendril/services/network_interfaces.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "tendril/services/log.h"

namespace tendril::services {

std::vector<std::string> RunningIpv4Addresses() {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) {
    throw std::runtime_error(
        std::string("cannot list the network interfaces: ") +
        std::strerror(errno));
  }
  std::vector<std::string> addresses;
  for (const ifaddrs* i = list; i != nullptr; i = i->ifa_next) {
    if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET) continue;
    if ((i->ifa_flags & IFF_RUNNING) == 0) continue;
    char text[INET_ADDRSTRLEN];
    const auto* in = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    if (inet_ntop(AF_INET, &in->sin_addr, text, sizeof text) != nullptr) {
      addresses.emplace_back(text);
    }
  }
  freeifaddrs(list);
  return addresses;
}

std::vector<std::string> MissingAddresses(
    const std::vector<std::string>& whitelist,
    const std::vector<std::string>& running) {
  std::vector<std::string> missing;
  for (const std::string& address : whitelist) {
    if (std::find(running.begin(), running.end(), address) == running.end()) {
      missing.push_back(address);
    }
  }
  return missing;
}

std::vector<std::string> WaitForRunningInterfaces(
    const std::vector<std::string>& whitelist,
    std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::vector<std::string> missing =
      MissingAddresses(whitelist, RunningIpv4Addresses());
  if (missing.empty()) return missing;
  std::string names;
  for (const std::string& a : missing) names += (names.empty() ? "" : ", ") + a;
  Logf(
      "waiting up to %g s for a running interface with %s (the UDP "
      "transport's whitelist)",
      std::chrono::duration<double>(timeout).count(), names.c_str());
  while (!missing.empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    missing = MissingAddresses(whitelist, RunningIpv4Addresses());
  }
  return missing;
}

}  // namespace tendril::services
