#pragma once

// ros2msg schemas of every Tendril DDS type, generated at build time from
// idl/*.idl by idl_to_ros2msg.

#include <string>
#include <vector>

namespace tendril::cli {

/// One IDL struct as an MCAP ros2msg schema.
struct Ros2MsgSchema {
  const char* dds_type;  ///< e.g. "tendril::msg::dds_::ArmState_"
  const char* name;      ///< e.g. "tendril/msg/ArmState"
  const char* text;      ///< .msg body, then its dependencies
};

/// Every struct of idl/, in definition order.
const std::vector<Ros2MsgSchema>& Ros2MsgSchemas();

}  // namespace tendril::cli
