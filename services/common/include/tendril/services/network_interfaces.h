#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace tendril::services {

/// The IPv4 addresses (dotted quads) of this network namespace's interfaces
/// that are running (IFF_RUNNING: up, with carrier).
///
/// Fast DDS 2.9's UDPv4 transport keeps, of its interface whitelist, only
/// the addresses this returns; a participant whose whitelist matches none
/// logs "All whitelist interfaces were filtered out" and binds to nothing
/// reachable, so it never discovers anyone. Throws std::runtime_error when
/// the interfaces cannot be listed.
std::vector<std::string> RunningIpv4Addresses();

/// The entries of `whitelist` that are not in `running` (pure: how
/// WaitForRunningInterfaces decides, tested without a network).
std::vector<std::string> MissingAddresses(
    const std::vector<std::string>& whitelist,
    const std::vector<std::string>& running);

/// Waits until every address of `whitelist` is on a running interface, or
/// `timeout` passed; logs once, naming the addresses, when it has to wait
/// (a service started at boot before its link, or a link whose carrier the
/// kernel reports a moment after it was set up). Returns the addresses
/// still missing at the end (empty: all there).
std::vector<std::string> WaitForRunningInterfaces(
    const std::vector<std::string>& whitelist,
    std::chrono::milliseconds timeout);

}  // namespace tendril::services
