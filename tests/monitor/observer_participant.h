// An observer's participant: the services' local transports, no statistics.
#pragma once

#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <string>

namespace tendril::monitor {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// A domain id (0..232) from text; -1 if it is not one.
inline int ParseDomain(const char* text) {
  if (text == nullptr || *text == '\0') return -1;
  char* end = nullptr;
  errno = 0;
  const long id = std::strtol(text, &end, 10);
  if (errno != 0 || *end != '\0' || id < 0 || id > 232) return -1;
  return static_cast<int>(id);
}

// A participant on `domain` (>= 0), else TENDRIL_DOMAIN_ID, else the
// profile's domain (0 for "builtin"). It takes the transports and initial peers
// of the services' own participant profile, so it finds them the way they find
// each other, but drops the fastdds.statistics property: an observer, like Fast
// DDS Monitor, publishes no statistics of its own. Returns nullptr and sets
// *error on failure.
inline dds::DomainParticipant* CreateObserverParticipant(
    const std::string& profile, int domain, const std::string& name,
    std::string* error) {
  dds::DomainParticipantFactory* factory =
      dds::DomainParticipantFactory::get_instance();
  // Fast DDS reads FASTRTPS_DEFAULT_PROFILES_FILE by itself; without it, the
  // project's file, as the services do.
  if (std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") == nullptr) {
    const char* env = std::getenv("TENDRIL_PROFILES");
    const std::string path = env != nullptr
                                 ? env
                                 : std::string(TENDRIL_SOURCE_DIR) +
                                       "/deploy/profiles/tendril_profiles.xml";
    struct stat st;
    if (stat(path.c_str(), &st) != 0 ||
        factory->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
      *error = "cannot load the QoS profiles " + path;
      return nullptr;
    }
  }
  // Reads FASTRTPS_DEFAULT_PROFILES_FILE now: the profile look-ups below do
  // not trigger it, unlike create_participant.
  factory->load_profiles();
  dds::DomainParticipantQos qos;
  eprosima::fastrtps::ParticipantAttributes attributes;
  // "builtin": Fast DDS's own defaults (UDPv4 with multicast discovery, and
  // shared memory), which is what Fast DDS Monitor itself runs with.
  if (profile != "builtin" &&
      (factory->get_participant_qos_from_profile(profile, qos) !=
           ReturnCode_t::RETCODE_OK ||
       eprosima::fastrtps::xmlparser::XMLProfileManager::
               fillParticipantAttributes(profile, attributes) !=
           eprosima::fastrtps::xmlparser::XMLP_ret::XML_OK)) {
    *error = "no participant profile " + profile;
    return nullptr;
  }
  auto& props = qos.properties().properties();
  for (auto it = props.begin(); it != props.end();) {
    it = it->name() == "fastdds.statistics" ? props.erase(it) : it + 1;
  }
  qos.name(name);
  if (domain < 0) {
    const char* env = std::getenv("TENDRIL_DOMAIN_ID");
    domain = env != nullptr ? ParseDomain(env)
                            : static_cast<int>(attributes.domainId);
    if (domain < 0) {
      *error = "TENDRIL_DOMAIN_ID is not a domain id from 0 to 232";
      return nullptr;
    }
  }
  dds::DomainParticipant* p = factory->create_participant(domain, qos);
  if (p == nullptr) {
    *error = "cannot create a participant on domain " + std::to_string(domain);
  }
  return p;
}

}  // namespace tendril::monitor
