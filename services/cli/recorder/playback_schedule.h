#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

// The player's options that need no DDS: topic remapping and when each
// recorded message is due. McapPlayer uses them; they are tested alone.

namespace tendril::cli {

/// One --remap FROM:=TO, both as ROS 2 topic names ("/tendril/x").
using TopicRemap = std::pair<std::string, std::string>;

/// Parses "FROM:=TO" (each a ROS 2 name "/tendril/x" or a DDS name
/// "rt/tendril/x"). Throws std::invalid_argument naming the argument when
/// ":=" is missing or a side is empty or not an absolute topic name.
TopicRemap ParseRemap(const std::string& arg);

/// The ROS 2 topic a recorded channel's topic is played under: the first
/// remap whose FROM it is, else itself.
std::string RemappedTopic(const std::vector<TopicRemap>& remaps,
                          const std::string& ros_topic);

/// Seconds after the start of a pass at which the message logged at
/// `log_time` (ns) is due, when the pass starts `start_offset_s` into the
/// recording (whose first played message is logged at `first_log_time`)
/// and plays at `rate`; nullopt for a message before the offset (skipped).
std::optional<double> DueSeconds(std::uint64_t first_log_time,
                                 std::uint64_t log_time, double start_offset_s,
                                 double rate);

}  // namespace tendril::cli
