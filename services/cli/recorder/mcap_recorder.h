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
#include <optional>
#include <string>
#include <vector>

#include "tendril/mcap/mcap_writer.h"
#include "tendril/replay/recorded_scene_view.h"
#include "tendril/services/node.h"

namespace tendril::cli {

/// What to record and where.
struct RecorderOptions {
  /// The MCAP file to write; with a split limit, the stem of the files
  /// (run.mcap: run_0.mcap, run_1.mcap, ...; see SplitFileName).
  std::string out;
  /// Topics to record, as ROS 2 names (/tendril/arm/state) or DDS names
  /// (rt/tendril/arm/state); empty records every rt/tendril/ topic.
  std::vector<std::string> topics;
  services::NodeOptions node;  ///< Profile and domain of the participant.
  mcap::McapWriterOptions writer;
  /// Split limits (0: none). A file is finished and the next begun before
  /// a message that would take it past max_file_bytes (its written bytes,
  /// the open chunk uncompressed and the message), or whose log time is
  /// max_file_duration_s or more after the file's first message.
  std::uint64_t max_file_bytes = 0;
  double max_file_duration_s = 0.0;
  /// Also write the 3D view: one foxglove.SceneUpdate (JSON) on
  /// /tendril/scene per recorded knot (replay::RecordedSceneView).
  bool scene_view = true;
  /// The scene the view draws; empty: the one each grasp request names.
  std::string scene_path;
};

/// The name of split file `index` of `out`: "run.mcap" gives "run_0.mcap",
/// "run_1.mcap", ...; a name without the .mcap extension gets "_N.mcap".
std::string SplitFileName(const std::string& out, int index);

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
/// With a split limit the recording goes into a series of files, each
/// self-contained: every schema and channel known so far, then the latest
/// message of every transient-local topic (as a late joiner would get it),
/// then what comes, and the lost-sample counts so far at its end.
/// Unless RecorderOptions::scene_view is off, the recording also carries
/// /tendril/scene: one foxglove.SceneUpdate (JSON, schema "jsonschema") per
/// knot of a requested plan, logged at the knot's receive time and built
/// from the request's scene, the partial mesh and the knot topics recorded
/// (replay::RecordedSceneView).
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
  /// Bytes written to the files.
  std::uint64_t file_bytes() const {
    return closed_bytes_ + writer_->stats().file_bytes;
  }
  /// The files written, in order (one without a split limit).
  const std::vector<std::string>& files() const { return files_; }
  /// SceneUpdate messages written on /tendril/scene.
  std::uint32_t scene_messages() const { return scene_sequence_; }
  /// Why knots were not drawn in the 3D view (empty: none, or no view).
  std::vector<std::string> scene_notes() const;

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
  // Writes one sample, first starting the next file when it would pass a
  // split limit.
  void Write(const Sample& s);
  // Finishes the current file (lost-sample metadata, summary).
  void FinishFile();
  // Opens the next split file and writes every schema, channel and latched
  // sample into it.
  void StartNextFile();
  // Feeds a written sample to the 3D view and writes the SceneUpdate it
  // gives, if any.
  void WriteSceneView(const Sample& s);
  std::uint16_t AddSchema(const std::string& name, const std::string& text,
                          const std::string& encoding = "ros2msg");
  std::uint16_t AddChannel(std::uint16_t schema, const std::string& topic,
                           const std::map<std::string, std::string>& meta,
                           const std::string& encoding = "cdr");

  RecorderOptions options_;
  std::unique_ptr<mcap::McapWriter> writer_;
  std::vector<std::string> files_;
  std::uint64_t closed_bytes_ = 0;  // Bytes of the finished files.
  std::uint64_t file_first_log_time_ = 0;
  bool file_has_messages_ = false;
  // Every schema and channel added so far, to repeat in each split file
  // (added in the same order, so their ids stay the same).
  struct SchemaDef {
    std::string name, text, encoding;
  };
  struct ChannelDef {
    std::uint16_t schema;
    std::string topic;
    std::map<std::string, std::string> metadata;
    std::string encoding;
  };
  std::vector<SchemaDef> schema_defs_;
  std::vector<ChannelDef> channel_defs_;
  std::map<std::uint16_t, bool> channel_latched_;  // by channel
  std::map<std::uint16_t, Sample> latched_;        // The latest, by channel
  std::map<std::uint16_t, std::string> channel_topics_;    // ROS 2 names
  std::unique_ptr<replay::RecordedSceneView> scene_view_;  // Or none.
  std::optional<std::uint16_t> scene_channel_;  // At the first SceneUpdate.
  std::uint32_t scene_sequence_ = 0;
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
