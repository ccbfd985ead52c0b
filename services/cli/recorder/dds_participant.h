#pragma once

// The participant the recorder and the player use: made as every service's
// (services::CreateParticipant: profiles, domain, participant id, DDS
// Security), bare because they need their own readers and writers of raw
// payloads.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <string>

#include "tendril/services/node.h"

namespace tendril::cli {

/// services::CreateParticipant(name, options) whose `listener` gets
/// discovery callbacks only (StatusMask::none(), so it never takes the
/// readers' data callbacks). `name` also picks the DDS Security identity
/// ("tendril-recorder" -> recorder) unless options.identity is set. Throws
/// std::runtime_error saying what failed.
eprosima::fastdds::dds::DomainParticipant* CreateRawParticipant(
    const std::string& name, const services::NodeOptions& options,
    eprosima::fastdds::dds::DomainParticipantListener* listener);

/// "rt/tendril/x" -> "/tendril/x".
std::string RosTopicName(const std::string& dds_topic);
/// "/tendril/x" -> "rt/tendril/x".
std::string DdsTopicName(const std::string& ros_topic);
/// "pkg/msg/Type" -> "pkg::msg::dds_::Type_" (fastddsgen -typeros2).
std::string DdsTypeName(const std::string& ros_type);

}  // namespace tendril::cli
