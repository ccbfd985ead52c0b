#pragma once

// The participant the recorder and the player use: the project's QoS
// profiles and domain choice (as services::Node), but created here because
// they need their own readers and writers of raw payloads.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <string>

#include "tendril/services/node.h"

namespace tendril::cli {

/// Creates a participant with `options`' profile and domain (-1: the
/// TENDRIL_DOMAIN_ID environment variable, else the profile's), after
/// loading the project's XML profiles like services::Node. `listener` gets
/// discovery callbacks only (StatusMask::none(), so it never takes the
/// readers' data callbacks). Throws std::runtime_error saying what failed.
eprosima::fastdds::dds::DomainParticipant* CreateRawParticipant(
    const services::NodeOptions& options,
    eprosima::fastdds::dds::DomainParticipantListener* listener);

/// "rt/tendril/x" -> "/tendril/x".
std::string RosTopicName(const std::string& dds_topic);
/// "/tendril/x" -> "rt/tendril/x".
std::string DdsTopicName(const std::string& ros_topic);
/// "pkg/msg/Type" -> "pkg::msg::dds_::Type_" (fastddsgen -typeros2).
std::string DdsTypeName(const std::string& ros_type);

}  // namespace tendril::cli
