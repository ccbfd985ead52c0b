#pragma once

#include <string>

namespace tendril::services {

/// The unicast ports a participant of id `participant_id` on `domain` takes
/// first, by the RTPS well-known port formula with Fast DDS's defaults
/// (port base 7400, domain gain 250, participant gain 2, offsets 10 and 11).
struct UnicastPorts {
  int metatraffic = 0;
  int user = 0;
};
UnicastPorts WellKnownUnicastPorts(int domain, int participant_id);

/// The lowest participant id in [0, max_id) whose two unicast ports on
/// `domain` have no Fast DDS shared-memory file in `shm_dir`
/// ("fastrtps_port<P>" or "fastrtps_port<P>_el"), or −1 when every id has one.
///
/// Why: Fast DDS 2.9 gives a new participant the ports of a killed one (its
/// ports look free), resets that "zombie" port, and processes that still map
/// the old segment keep writing into it, so the restarted service never
/// receives their data over shared memory (fixed upstream after 2.9). A fresh
/// id sidesteps the reset. Ports still taken at creation are moved on by Fast
/// DDS itself, so a race between two starting processes is harmless.
int UnusedShmParticipantId(int domain, const std::string& shm_dir = "/dev/shm",
                           int max_id = 120);

}  // namespace tendril::services
