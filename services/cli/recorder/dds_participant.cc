#include "dds_participant.h"
namespace tendril::cli {

namespace dds = eprosima::fastdds::dds;

dds::DomainParticipant* CreateRawParticipant(
    const std::string& name, const services::NodeOptions& options,
    dds::DomainParticipantListener* listener) {
  services::NodeOptions with_listener = options;
  with_listener.listener = listener;
  return services::CreateParticipant(name, with_listener,
                                     dds::StatusMask::none());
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
