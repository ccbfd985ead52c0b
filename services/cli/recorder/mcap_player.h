#pragma once

#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "playback_schedule.h"
#include "tendril/mcap/mcap_reader.h"
#include "tendril/services/node.h"

namespace tendril::cli {

/// What to play and how.
struct PlayerOptions {
  std::string file;
  /// Topics to play (ROS 2 or DDS names); empty plays every cdr channel.
  std::vector<std::string> topics;
  double rate = 1.0;  ///< Time scale: 2 plays twice as fast.
  /// Each FROM topic is published under TO instead (ROS 2 names).
  std::vector<TopicRemap> remaps;
  /// Start this many seconds into the recording (earlier messages are
  /// skipped; in every pass with `loop`).
  double start_offset_s = 0.0;
  /// Play again from the offset after the end, until stopped.
  bool loop = false;
  /// Before the first sample (and after the subscriber wait), wait until
  /// `resume()` returns true.
  bool start_paused = false;
  /// Before the first sample, wait until every played topic has at least
  /// this many matched readers (0: do not wait).
  int wait_for_subscribers = 0;
  double wait_timeout_s = 30.0;  ///< Limit of that wait.
  double ack_timeout_s = 10.0;   ///< Limit of the final acknowledgment wait.
  services::NodeOptions node;
};

/// What McapPlayer published.
struct PlayResult {
  std::uint64_t published = 0;
  std::uint64_t passes = 0;   ///< Complete passes over the recording.
  std::uint64_t refused = 0;  ///< Samples DDS would not take.
  bool all_acknowledged = true;
  std::map<std::string, std::uint64_t> per_topic;  ///< ROS 2 topic -> count
};

/// Republishes an MCAP recording (ros2 profile, cdr) on DDS: one raw-payload
/// writer per channel under the DDS type and topic names the recording's
/// schema and topic map to, with the recorded QoS (reliability and
/// durability from offered_qos_profiles); samples in log-time order (ties
/// in file order) at the recorded timing scaled by `rate`. Before exiting
/// it waits for reliable samples to be acknowledged. Opening validates the
/// whole file first: an invalid file throws McapError naming the offset
/// and nothing is published.
class McapPlayer {
 public:
  /// Reads and validates the file, creates the participant and writers.
  explicit McapPlayer(PlayerOptions options);
  ~McapPlayer();
  McapPlayer(const McapPlayer&) = delete;
  McapPlayer& operator=(const McapPlayer&) = delete;

  /// Plays until the end (with `loop`, forever) or until `stop()` returns
  /// true; with `start_paused`, first polls `resume()` (every 50 ms) until
  /// it returns true. Throws std::runtime_error if subscribers were
  /// required and did not come.
  PlayResult Play(const std::function<bool()>& stop,
                  const std::function<bool()>& resume = {});

 private:
  struct Output {
    std::string topic;  // ROS 2 name, as published (remapped)
    eprosima::fastdds::dds::DataWriter* writer = nullptr;
    bool reliable = false;
  };

  PlayerOptions options_;
  mcap::McapReader reader_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  std::vector<eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::uint16_t, Output> outputs_;  // by channel id
  // The first log time of each channel's messages.
  std::map<std::uint16_t, std::uint64_t> first_log_time_;
  std::vector<std::string> skipped_;  // channels security did not allow
};

}  // namespace tendril::cli
