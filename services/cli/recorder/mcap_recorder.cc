#include "mcap_recorder.h"

#include <chrono>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <sstream>
#include <stdexcept>

#include "dds_participant.h"
#include "ros2msg_schemas.h"
#include "tendril/scene_view/foxglove_scene.h"
#include "tendril/services/log.h"
#include "tendril/services/raw_payload_type.h"

namespace tendril::cli {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

constexpr const char* kDdsPrefix = "rt/tendril/";

std::uint64_t NowNs() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::system_clock::now().time_since_epoch())
          .count());
}

std::uint64_t ToNs(const eprosima::fastrtps::rtps::Time_t& t) {
  const std::int64_t ns = t.to_ns();
  return ns > 0 ? static_cast<std::uint64_t>(ns) : 0;
}

void Duration(std::ostringstream& out, const char* name,
              const eprosima::fastrtps::Duration_t& d) {
  out << "  " << name << ":\n    sec: " << d.seconds
      << "\n    nsec: " << d.nanosec << "\n";
}

}  // namespace

std::string OfferedQosYaml(const eprosima::fastrtps::WriterQos& qos) {
  std::ostringstream out;
  const bool reliable = qos.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS;
  const bool transient = qos.m_durability.kind != dds::VOLATILE_DURABILITY_QOS;
  int liveliness = 1;  // automatic
  if (qos.m_liveliness.kind == dds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS)
    liveliness = 2;
  if (qos.m_liveliness.kind == dds::MANUAL_BY_TOPIC_LIVELINESS_QOS)
    liveliness = 3;
  out << "- history: 3\n  depth: 0\n"
      << "  reliability: " << (reliable ? 1 : 2) << "\n"
      << "  durability: " << (transient ? 1 : 2) << "\n";
  Duration(out, "deadline", qos.m_deadline.period);
  Duration(out, "lifespan", qos.m_lifespan.duration);
  out << "  liveliness: " << liveliness << "\n";
  Duration(out, "liveliness_lease_duration", qos.m_liveliness.lease_duration);
  out << "  avoid_ros_namespace_conventions: false\n";
  return out.str();
}

// One subscription: takes every sample on a DDS thread and queues it.
class McapRecorder::TopicReader : public dds::DataReaderListener {
 public:
  TopicReader(McapRecorder* recorder, std::uint16_t channel, RecordedTopic info)
      : recorder_(recorder), channel_(channel), info_(std::move(info)) {}

  void on_data_available(dds::DataReader* r) override {
    services::RawPayloadType::type data;
    dds::SampleInfo si;
    while (r->take_next_sample(&data, &si) == ReturnCode_t::RETCODE_OK) {
      if (!si.valid_data) continue;
      const std::uint64_t received = ToNs(si.reception_timestamp);
      const std::uint64_t log_time = received != 0 ? received : NowNs();
      const std::uint64_t source = ToNs(si.source_timestamp);
      recorder_->Enqueue({channel_,
                          static_cast<std::uint32_t>(
                              si.sample_identity.sequence_number().to64long()),
                          log_time, source != 0 ? source : log_time,
                          std::move(data)});
      data = services::RawPayloadType::type();
    }
  }
  void on_sample_lost(dds::DataReader*,
                      const dds::SampleLostStatus& status) override {
    lost_.store(static_cast<std::uint64_t>(status.total_count));
  }

  dds::DataReader* reader = nullptr;
  std::uint16_t channel() const { return channel_; }
  RecordedTopic info() const {
    RecordedTopic t = info_;
    t.lost = lost_.load();
    return t;
  }
  // Counts one written message; true for the topic's first.
  bool CountMessage() { return ++info_.messages == 1; }

 private:
  McapRecorder* recorder_;
  std::uint16_t channel_;
  RecordedTopic info_;
  std::atomic<std::uint64_t> lost_{0};
};

std::string SplitFileName(const std::string& out, int index) {
  const std::string ext = ".mcap";
  const bool has_ext =
      out.size() > ext.size() &&
      out.compare(out.size() - ext.size(), ext.size(), ext) == 0;
  return (has_ext ? out.substr(0, out.size() - ext.size()) : out) + "_" +
         std::to_string(index) + ext;
}

McapRecorder::McapRecorder(RecorderOptions options)
    : options_(std::move(options)) {
  const bool split =
      options_.max_file_bytes > 0 || options_.max_file_duration_s > 0.0;
  files_.push_back(split ? SplitFileName(options_.out, 0) : options_.out);
  writer_ = std::make_unique<mcap::McapWriter>(files_.back(), options_.writer);
  if (options_.scene_view) {
    scene_view_ =
        std::make_unique<replay::RecordedSceneView>(options_.scene_path);
  }
  participant_ = CreateRawParticipant("tendril-recorder", options_.node, this);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (subscriber_ == nullptr)
    throw std::runtime_error("record: cannot create a subscriber");
}

McapRecorder::~McapRecorder() {
  if (participant_ == nullptr) return;
  for (auto& [name, r] : readers_) {
    if (r->reader != nullptr) subscriber_->delete_datareader(r->reader);
  }
  if (subscriber_ != nullptr) participant_->delete_subscriber(subscriber_);
  for (auto* t : dds_topics_) participant_->delete_topic(t);
  participant_->set_listener(nullptr);
  dds::DomainParticipantFactory::get_instance()->delete_participant(
      participant_);
}

bool McapRecorder::Wanted(const std::string& dds_topic) const {
  if (dds_topic.rfind(kDdsPrefix, 0) != 0) return false;
  if (options_.topics.empty()) return true;
  for (const std::string& t : options_.topics) {
    if (t == dds_topic || t == RosTopicName(dds_topic)) return true;
  }
  return false;
}

void McapRecorder::on_publisher_discovery(
    dds::DomainParticipant*,
    eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) {
  if (info.status !=
      eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER)
    return;
  const std::string topic = info.info.topicName().to_string();
  if (!Wanted(topic)) return;
  std::lock_guard<std::mutex> lock(mutex_);
  pending_.push_back(
      {topic, info.info.typeName().to_string(), info.info.m_qos});
  cv_.notify_all();
}

void McapRecorder::Subscribe(const Discovered& d) {
  if (readers_.count(d.dds_topic) != 0) return;  // the first writer's QoS
  // Schema: the generated ros2msg for our types, none for others.
  std::uint16_t schema = 0;
  std::string schema_name;
  for (const Ros2MsgSchema& s : Ros2MsgSchemas()) {
    if (d.dds_type == s.dds_type) {
      schema_name = s.name;
      auto it = schemas_.find(d.dds_type);
      schema =
          it != schemas_.end()
              ? it->second
              : (schemas_[d.dds_type] = AddSchema(s.name, std::string(s.text)));
    }
  }
  const std::uint16_t channel =
      AddChannel(schema, RosTopicName(d.dds_topic),
                 {{"offered_qos_profiles", OfferedQosYaml(d.qos)}});
  channel_latched_[channel] =
      d.qos.m_durability.kind != dds::VOLATILE_DURABILITY_QOS;

  dds::TypeSupport type(new services::RawPayloadType(d.dds_type));
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK &&
      participant_->find_type(d.dds_type).empty()) {
    throw std::runtime_error("record: cannot register type " + d.dds_type);
  }
  dds::Topic* topic = participant_->create_topic(d.dds_topic, d.dds_type,
                                                 dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr)
    throw std::runtime_error("record: cannot create topic " + d.dds_topic);
  dds_topics_.push_back(topic);

  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  const bool reliable =
      d.qos.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS;
  const bool transient =
      d.qos.m_durability.kind != dds::VOLATILE_DURABILITY_QOS;
  qos.reliability().kind = reliable ? dds::RELIABLE_RELIABILITY_QOS
                                    : dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = transient ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                    : dds::VOLATILE_DURABILITY_QOS;
  qos.ownership().kind = d.qos.m_ownership.kind;
  qos.history().kind = dds::KEEP_ALL_HISTORY_QOS;
  qos.resource_limits().max_samples = 100000;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().max_samples_per_instance = 100000;
  qos.resource_limits().allocated_samples = 64;
  qos.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;

  RecordedTopic info;
  info.topic = RosTopicName(d.dds_topic);
  info.type = schema_name.empty() ? d.dds_type : schema_name;
  info.reliable = reliable;
  info.transient_local = transient;
  auto listener = std::make_unique<TopicReader>(this, channel, info);
  listener->reader = subscriber_->create_datareader(
      topic, qos, listener.get(),
      dds::StatusMask::data_available() << dds::StatusMask::sample_lost());
  if (listener->reader == nullptr) {
    throw std::runtime_error("record: cannot create a reader of " +
                             d.dds_topic);
  }
  readers_[d.dds_topic] = std::move(listener);
}

void McapRecorder::Enqueue(Sample&& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  queue_.push_back(std::move(s));
  cv_.notify_all();
}

void McapRecorder::WriteQueued() {
  std::vector<Sample> batch;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    batch.swap(queue_);
  }
  std::map<std::uint16_t, TopicReader*> by_channel;
  for (auto& [name, r] : readers_) by_channel[r->channel()] = r.get();
  for (const Sample& s : batch) {
    Write(s);
    WriteSceneView(s);
    TopicReader* reader = by_channel.at(s.channel);
    if (reader->CountMessage()) {
      // Progress a person (or a test) can wait for, like rosbag2's.
      services::Logf("first message on %s", reader->info().topic.c_str());
    }
  }
}

void McapRecorder::Run(const std::function<bool()>& stop) {
  while (!stop()) {
    std::vector<Discovered> discovered;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(100),
                   [&] { return !pending_.empty() || queue_.size() >= 64; });
      discovered.swap(pending_);
    }
    for (const Discovered& d : discovered) Subscribe(d);
    WriteQueued();
  }
  // Unsubscribe first so nothing is queued after the last write.
  for (auto& [name, r] : readers_) {
    subscriber_->delete_datareader(r->reader);
    r->reader = nullptr;
  }
  WriteQueued();
  FinishFile();
}

void McapRecorder::WriteSceneView(const Sample& s) {
  if (!scene_view_) return;
  const std::optional<std::string> update =
      scene_view_->Take(channel_topics_[s.channel], s.data, s.log_time);
  if (!update) return;
  if (!scene_channel_) {
    const std::uint16_t schema =
        AddSchema(scene_view::kSceneSchemaName,
                  scene_view::SceneUpdateJsonSchema(), "jsonschema");
    scene_channel_ = AddChannel(schema, scene_view::kSceneTopic, {}, "json");
  }
  Sample view{*scene_channel_, ++scene_sequence_, s.log_time, s.log_time,
              std::vector<std::uint8_t>(update->begin(), update->end())};
  Write(view);
}

std::vector<std::string> McapRecorder::scene_notes() const {
  return scene_view_ ? scene_view_->notes() : std::vector<std::string>{};
}

std::uint16_t McapRecorder::AddSchema(const std::string& name,
                                      const std::string& text,
                                      const std::string& encoding) {
  schema_defs_.push_back({name, text, encoding});
  return writer_->AddSchema(name, encoding, text);
}

std::uint16_t McapRecorder::AddChannel(
    std::uint16_t schema, const std::string& topic,
    const std::map<std::string, std::string>& meta,
    const std::string& encoding) {
  channel_defs_.push_back({schema, topic, meta, encoding});
  const std::uint16_t id = writer_->AddChannel(schema, topic, encoding, meta);
  channel_topics_[id] = topic;
  return id;
}

void McapRecorder::Write(const Sample& s) {
  if (file_has_messages_) {
    const bool too_big =
        options_.max_file_bytes > 0 &&
        writer_->stats().file_bytes + writer_->pending_bytes() + s.data.size() >
            options_.max_file_bytes;
    const bool too_long =
        options_.max_file_duration_s > 0.0 &&
        s.log_time >= file_first_log_time_ &&
        1e-9 * static_cast<double>(s.log_time - file_first_log_time_) >=
            options_.max_file_duration_s;
    if (too_big || too_long) StartNextFile();
  }
  if (!file_has_messages_) {
    file_has_messages_ = true;
    file_first_log_time_ = s.log_time;
  }
  writer_->WriteMessage(s.channel, s.sequence, s.log_time, s.publish_time,
                        s.data);
  if (channel_latched_[s.channel]) latched_[s.channel] = s;
}

void McapRecorder::FinishFile() {
  mcap::Metadata lost{"tendril_lost_samples", {}};
  for (const RecordedTopic& t : topics())
    lost.metadata[t.topic] = std::to_string(t.lost);
  writer_->WriteMetadata(lost);
  writer_->Close();
}

void McapRecorder::StartNextFile() {
  FinishFile();
  closed_bytes_ += writer_->stats().file_bytes;
  files_.push_back(
      SplitFileName(options_.out, static_cast<int>(files_.size())));
  writer_ = std::make_unique<mcap::McapWriter>(files_.back(), options_.writer);
  services::Log("continuing in " + files_.back());
  for (const SchemaDef& d : schema_defs_) {
    writer_->AddSchema(d.name, d.encoding, d.text);
  }
  for (const ChannelDef& c : channel_defs_) {
    writer_->AddChannel(c.schema, c.topic, c.encoding, c.metadata);
  }
  // The latched state first, as a late joiner would get it; its log time is
  // when it was received, before the file's other messages.
  for (const auto& [channel, s] : latched_) {
    writer_->WriteMessage(s.channel, s.sequence, s.log_time, s.publish_time,
                          s.data);
  }
  file_has_messages_ = false;
}

std::vector<RecordedTopic> McapRecorder::topics() const {
  std::vector<RecordedTopic> out;
  for (const auto& [name, r] : readers_) out.push_back(r->info());
  return out;
}

}  // namespace tendril::cli
