#include "tendril/services/shm_participant_id.h"

#include <sys/stat.h>

namespace tendril::services {
namespace {

bool PortHasFile(const std::string& shm_dir, int port) {
  const std::string base = shm_dir + "/fastrtps_port" + std::to_string(port);
  struct stat st;
  return stat(base.c_str(), &st) == 0 || stat((base + "_el").c_str(), &st) == 0;
}

}  // namespace

UnicastPorts WellKnownUnicastPorts(int domain, int participant_id) {
  const int base = 7400 + 250 * domain + 2 * participant_id;
  return {base + 10, base + 11};
}

int UnusedShmParticipantId(int domain, const std::string& shm_dir, int max_id) {
  for (int id = 0; id < max_id; ++id) {
    const UnicastPorts ports = WellKnownUnicastPorts(domain, id);
    if (!PortHasFile(shm_dir, ports.metatraffic) &&
        !PortHasFile(shm_dir, ports.user)) {
      return id;
    }
  }
  return -1;
}

}  // namespace tendril::services
