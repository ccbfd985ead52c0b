#include "tendril/services/network_interfaces.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace tendril::services {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// The running IPv4 addresses as iproute2 lists them: an independent reading
// of the same kernel state (netlink instead of getifaddrs' flags).
std::vector<std::string> RunningAddressesFromIp() {
  std::vector<std::string> addresses;
  FILE* pipe = popen(
      "ip -o link show up 2>/dev/null | awk -F': ' '/LOWER_UP/ {print $2}' "
      "| sed 's/@.*//' | while read -r dev; do ip -o -4 addr show dev "
      "\"$dev\" 2>/dev/null; done | awk '{sub(/\\/.*/, \"\", $4); print $4}'",
      "r");
  if (pipe == nullptr) return addresses;
  char line[256];
  while (fgets(line, sizeof line, pipe) != nullptr) {
    std::string a(line);
    while (!a.empty() && (a.back() == '\n' || a.back() == ' ')) a.pop_back();
    if (!a.empty()) addresses.push_back(a);
  }
  pclose(pipe);
  return addresses;
}

TEST(MissingAddresses, KeepsTheWhitelistEntriesNotRunningInOrder) {
  EXPECT_TRUE(MissingAddresses({}, {"127.0.0.1"}).empty());
  EXPECT_TRUE(
      MissingAddresses({"10.0.0.2"}, {"127.0.0.1", "10.0.0.2"}).empty());
  EXPECT_EQ(MissingAddresses({"10.0.0.3", "127.0.0.1", "10.0.0.1"},
                             {"127.0.0.1", "10.0.0.2"}),
            (std::vector<std::string>{"10.0.0.3", "10.0.0.1"}));
  // An address is compared whole, not as a prefix.
  EXPECT_EQ(MissingAddresses({"10.0.0.1"}, {"10.0.0.10"}),
            (std::vector<std::string>{"10.0.0.1"}));
}

TEST(RunningIpv4Addresses, AgreesWithIproute2) {
  const std::vector<std::string> ours = RunningIpv4Addresses();
  const std::vector<std::string> theirs = RunningAddressesFromIp();
  if (theirs.empty()) GTEST_SKIP() << "ip lists no running IPv4 address here";
  std::vector<std::string> a = ours, b = theirs;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
}

TEST(WaitForRunningInterfaces, ReturnsAtOnceWhenEveryAddressIsRunning) {
  const std::vector<std::string> running = RunningIpv4Addresses();
  if (running.empty()) GTEST_SKIP() << "no running IPv4 interface here";
  EXPECT_TRUE(WaitForRunningInterfaces(running, milliseconds(0)).empty());
  EXPECT_TRUE(WaitForRunningInterfaces({}, milliseconds(0)).empty());
}

TEST(WaitForRunningInterfaces, GivesUpAfterTheTimeoutNamingWhatIsMissing) {
  // 192.0.2.0/24 is TEST-NET-1 (RFC 5737): no interface has it.
  const std::vector<std::string> running = RunningIpv4Addresses();
  ASSERT_FALSE(Contains(running, "192.0.2.77"));
  std::vector<std::string> whitelist{"192.0.2.77"};
  whitelist.insert(whitelist.end(), running.begin(), running.end());
  const auto start = steady_clock::now();
  const std::vector<std::string> missing =
      WaitForRunningInterfaces(whitelist, milliseconds(300));
  EXPECT_GE(steady_clock::now() - start, milliseconds(300));
  EXPECT_EQ(missing, std::vector<std::string>{"192.0.2.77"});
}

}  // namespace
}  // namespace tendril::services
