#pragma once

#include <fastrtps/qos/WriterQos.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tendril/mcap/mcap_writer.h"
#include "tendril/services/node.h"

namespace tendril::cli {

/// What to record and where.
struct RecorderOptions {
  std::string out;  ///< The MCAP file to write.
  /// Topics to record, as ROS 2 names (/tendril/arm/state) or DDS names
  /// (rt/tendril/arm/state); empty records every rt/tendril/ topic.
  std::vector<std::string> topics;
  services::NodeOptions node;  ///< Profile and domain of the participant.
  mcap::McapWriterOptions writer;
};

/// What was recorded on one topic.
struct RecordedTopic {
  std::string topic;  ///< ROS 2 name
  std::string type;   ///< ROS 2 schema name pkg/msg/Type
  bool reliable = false;
  bool transient_local = false;
  std::uint64_t messages = 0;
  std::uint64_t lost = 0;  ///< Samples DDS reported lost (on_sample_lost)
};

/// Records rt/tendril/ topics of a DDS domain into an MCAP file (profile
/// ros2, zstd chunks): it watches publisher discovery and, for every
/// matching topic (also ones that appear later), subscribes with a raw
/// payload type and QoS that matches the writer (reliable and
/// transient-local where the writer is; keep-all history). Each message is
/// the payload as received, encapsulation included, with log_time = receive
/// time, publish_time = source timestamp, sequence = the writer's sequence
/// number (low 32 bits). Channels carry rosbag2's offered_qos_profiles.
/// Throws std::runtime_error / McapError when the participant or the file
/// cannot be created.
class McapRecorder : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit McapRecorder(RecorderOptions options);
  ~McapRecorder() override;
  McapRecorder(const McapRecorder&) = delete;
  McapRecorder& operator=(const McapRecorder&) = delete;

  /// Records until `stop()` returns true (checked every 100 ms), then
  /// unsubscribes, writes what is queued, a Metadata record
  /// "tendril_lost_samples" (topic -> count) and closes the file. Throws
  /// McapError when writing fails (e.g. disk full; the file is then
  /// recoverable up to its last chunk).
  void Run(const std::function<bool()>& stop);

  /// Per-topic counts (valid after Run).
  std::vector<RecordedTopic> topics() const;
  /// Bytes written to the file.
  std::uint64_t file_bytes() const { return writer_.stats().file_bytes; }

  void on_publisher_discovery(
      eprosima::fastdds::dds::DomainParticipant*,
      eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;

 private:
  struct Discovered {
    std::string dds_topic;
    std::string dds_type;
    eprosima::fastrtps::WriterQos qos;
  };
  struct Sample {
    std::uint16_t channel;
    std::uint32_t sequence;
    std::uint64_t log_time;
    std::uint64_t publish_time;
    std::vector<std::uint8_t> data;
  };
  class TopicReader;

  bool Wanted(const std::string& dds_topic) const;
  void Subscribe(const Discovered& d);
  void Enqueue(Sample&& s);
  void WriteQueued();

  RecorderOptions options_;
  mcap::McapWriter writer_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;

  mutable std::mutex mutex_;  // guards pending_, queue_
  std::condition_variable cv_;
  std::vector<Discovered> pending_;
  std::vector<Sample> queue_;

  // Main thread only.
  std::map<std::string, std::unique_ptr<TopicReader>> readers_;  // by DDS topic
  std::map<std::string, std::uint16_t> schemas_;                 // by DDS type
  std::vector<eprosima::fastdds::dds::Topic*> dds_topics_;
};

/// rosbag2's offered_qos_profiles YAML (integer enums) for one writer QoS
/// (history is not discoverable: 3 "unknown", depth 0).
std::string OfferedQosYaml(const eprosima::fastrtps::WriterQos& qos);

}  // namespace tendril::cli
