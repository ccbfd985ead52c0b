#include "playback_schedule.h"

#include <stdexcept>

namespace tendril::cli {

namespace {

// "rt/tendril/x" -> "/tendril/x"; a ROS 2 name stays.
std::string AsRosName(const std::string& topic) {
  return topic.rfind("rt/", 0) == 0 ? topic.substr(2) : topic;
}

}  // namespace

TopicRemap ParseRemap(const std::string& arg) {
  const std::size_t at = arg.find(":=");
  if (at == std::string::npos) {
    throw std::invalid_argument("--remap " + arg + ": expected FROM:=TO");
  }
  TopicRemap r{AsRosName(arg.substr(0, at)), AsRosName(arg.substr(at + 2))};
  for (const std::string* side : {&r.first, &r.second}) {
    if (side->size() < 2 || side->front() != '/') {
      throw std::invalid_argument("--remap " + arg +
                                  ": each side must be a topic name such as "
                                  "/tendril/arm/state");
    }
  }
  return r;
}

std::string RemappedTopic(const std::vector<TopicRemap>& remaps,
                          const std::string& ros_topic) {
  for (const TopicRemap& r : remaps) {
    if (r.first == ros_topic) return r.second;
  }
  return ros_topic;
}

std::optional<double> DueSeconds(std::uint64_t first_log_time,
                                 std::uint64_t log_time, double start_offset_s,
                                 double rate) {
  const double since_s =
      log_time >= first_log_time
          ? static_cast<double>(log_time - first_log_time) * 1e-9
          : 0.0;
  if (since_s < start_offset_s) return std::nullopt;
  return (since_s - start_offset_s) / rate;
}

}  // namespace tendril::cli
