#include "dds_participant.h"

#include <sys/stat.h>

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <optional>
#include <stdexcept>

#include "tendril/services/arg_parser.h"

namespace tendril::cli {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

dds::DomainParticipant* CreateRawParticipant(
    const services::NodeOptions& options,
    dds::DomainParticipantListener* listener) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  if (std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") == nullptr) {
    const char* env = std::getenv("TENDRIL_PROFILES");
    const std::string path = env != nullptr
                                 ? env
                                 : std::string(TENDRIL_SOURCE_DIR) +
                                       "/deploy/profiles/tendril_profiles.xml";
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 ||
        factory->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot load the QoS profiles " + path);
    }
  }
  int domain = options.domain_id;
  if (domain < 0) {
    if (const char* env = std::getenv("TENDRIL_DOMAIN_ID")) {
      const std::optional<long> id = services::ParseInteger(env);
      if (!id || *id < 0 || *id > 232) {
        throw std::runtime_error(std::string("TENDRIL_DOMAIN_ID='") + env +
                                 "' is not a domain id from 0 to 232");
      }
      domain = static_cast<int>(*id);
    }
  }
  dds::DomainParticipant* p =
      domain >= 0
          ? factory->create_participant_with_profile(
                domain, options.participant_profile, listener,
                dds::StatusMask::none())
          : factory->create_participant_with_profile(
                options.participant_profile, listener, dds::StatusMask::none());
  if (p == nullptr) {
    throw std::runtime_error("cannot create a participant with profile " +
                             options.participant_profile);
  }
  return p;
}

std::string RosTopicName(const std::string& dds_topic) {
  return dds_topic.rfind("rt/", 0) == 0 ? dds_topic.substr(2) : dds_topic;
}

std::string DdsTopicName(const std::string& ros_topic) {
  return ros_topic.rfind("/", 0) == 0 ? "rt" + ros_topic : ros_topic;
}

std::string DdsTypeName(const std::string& ros_type) {
  std::string out = ros_type;
  for (std::size_t p; (p = out.find('/')) != std::string::npos;)
    out.replace(p, 1, "::");
  const std::size_t last = out.rfind("::");
  if (last == std::string::npos) return out;
  return out.substr(0, last) + "::dds_::" + out.substr(last + 2) + "_";
}

}  // namespace tendril::cli
