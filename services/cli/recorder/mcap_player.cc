#include "mcap_player.h"

#include <chrono>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <optional>
#include <stdexcept>
#include <thread>

#include "dds_participant.h"
#include "tendril/services/log.h"
#include "tendril/services/raw_payload_type.h"

namespace tendril::cli {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

// The player's participant name; its DDS Security identity follows from it.
constexpr const char* kPlayerName = "tendril-player";

// The integer after "key: " in rosbag2's offered_qos_profiles (first
// profile), or `otherwise`.
int QosValue(const std::map<std::string, std::string>& metadata,
             const std::string& key, int otherwise) {
  auto it = metadata.find("offered_qos_profiles");
  if (it == metadata.end()) return otherwise;
  const std::string& yaml = it->second;
  const std::size_t at = yaml.find(key + ": ");
  if (at == std::string::npos) return otherwise;
  try {
    return std::stoi(yaml.substr(at + key.size() + 2));
  } catch (const std::exception&) {
    return otherwise;
  }
}

bool Selected(const std::vector<std::string>& wanted,
              const std::string& ros_topic) {
  if (wanted.empty()) return true;
  for (const std::string& w : wanted) {
    if (w == ros_topic || w == DdsTopicName(ros_topic)) return true;
  }
  return false;
}

}  // namespace

McapPlayer::McapPlayer(PlayerOptions options)
    : options_(std::move(options)),
      // Chunks are indexed without decompressing them; the pass below
      // decompresses and checks each once (throwing the McapError Open
      // would have thrown) before anything is published.
      reader_(mcap::McapReader::Open(options_.file,
                                     {.check_chunks_on_open = false})) {
  if (!(options_.rate > 0))
    throw std::runtime_error("play: --rate must be > 0");
  if (!(options_.start_offset_s >= 0))
    throw std::runtime_error("play: --start-offset must be >= 0");
  // The largest payload per channel sizes its writer's buffers; the first
  // log time per channel (messages come in log-time order) is where the
  // played topics start.
  std::map<std::uint16_t, std::uint32_t> max_size;
  reader_.ForEachMessage([&](const mcap::MessageView& m) {
    auto& s = max_size[m.channel_id];
    s = std::max<std::uint32_t>(s, static_cast<std::uint32_t>(m.data.size()));
    first_log_time_.emplace(m.channel_id, m.log_time);
  });
  // Channels of one type share its registration: size it for the largest.
  std::map<std::string, std::uint32_t> max_by_type;
  for (const auto& [id, channel] : reader_.channels()) {
    auto schema = reader_.schemas().find(channel.schema_id);
    if (schema == reader_.schemas().end()) continue;
    auto& s = max_by_type[DdsTypeName(schema->second.name)];
    s = std::max(s, max_size[id]);
  }
  participant_ = CreateRawParticipant(kPlayerName, options_.node, nullptr);
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  if (publisher_ == nullptr)
    throw std::runtime_error("play: cannot create a publisher");
  for (const auto& [id, channel] : reader_.channels()) {
    if (channel.message_encoding != "cdr" ||
        !Selected(options_.topics, channel.topic))
      continue;
    auto schema = reader_.schemas().find(channel.schema_id);
    if (schema == reader_.schemas().end())
      continue;  // no type name to publish under
    const std::string type_name = DdsTypeName(schema->second.name);
    if (participant_->find_type(type_name).empty()) {
      dds::TypeSupport type(
          new services::RawPayloadType(type_name, max_by_type[type_name]));
      if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
        throw std::runtime_error("play: cannot register type " + type_name);
      }
    }
    const std::string ros_topic = RemappedTopic(options_.remaps, channel.topic);
    const std::string dds_topic = DdsTopicName(ros_topic);
    dds::Topic* topic = nullptr;
    for (dds::Topic* t : topics_) {
      if (t->get_name() == dds_topic) topic = t;
    }
    if (topic == nullptr) {
      topic = participant_->create_topic(dds_topic, type_name,
                                         dds::TOPIC_QOS_DEFAULT);
      if (topic == nullptr)
        throw std::runtime_error("play: cannot create topic " + dds_topic);
      topics_.push_back(topic);
    }
    dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
    const bool reliable = QosValue(channel.metadata, "reliability", 1) == 1;
    const bool transient = QosValue(channel.metadata, "durability", 2) == 1;
    qos.reliability().kind = reliable ? dds::RELIABLE_RELIABILITY_QOS
                                      : dds::BEST_EFFORT_RELIABILITY_QOS;
    qos.durability().kind = transient ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                      : dds::VOLATILE_DURABILITY_QOS;
    if (transient) {
      qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;  // latched: the latest
      qos.history().depth = 1;
    } else if (reliable) {
      qos.history().kind = dds::KEEP_ALL_HISTORY_QOS;
    } else {
      qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = 8;
    }
    qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(5.0);
    qos.endpoint().history_memory_policy =
        eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    dds::DataWriter* w = publisher_->create_datawriter(topic, qos);
    if (w == nullptr && !options_.node.security_dir.empty()) {
      // Access control refused the writer: this identity may not publish
      // the topic (the player's permissions leave out what moves the arm).
      services::Log("play: not playing " + channel.topic +
                    ": DDS Security does not let identity " +
                    services::SecurityIdentity(kPlayerName, options_.node) +
                    " publish it");
      skipped_.push_back(channel.topic);
      continue;
    }
    if (w == nullptr)
      throw std::runtime_error("play: cannot create a writer of " + dds_topic);
    outputs_[id] = {ros_topic, w, reliable};
  }
  if (outputs_.empty() && !skipped_.empty())
    throw std::runtime_error(
        "play: identity " +
        services::SecurityIdentity(kPlayerName, options_.node) +
        " may publish none of the channels of " + options_.file);
  if (outputs_.empty())
    throw std::runtime_error("play: no cdr channel to play in " +
                             options_.file);
}

McapPlayer::~McapPlayer() {
  if (participant_ == nullptr) return;
  for (auto& [id, o] : outputs_) publisher_->delete_datawriter(o.writer);
  if (publisher_ != nullptr) participant_->delete_publisher(publisher_);
  for (auto* t : topics_) participant_->delete_topic(t);
  dds::DomainParticipantFactory::get_instance()->delete_participant(
      participant_);
}

PlayResult McapPlayer::Play(const std::function<bool()>& stop,
                            const std::function<bool()>& resume) {
  using Clock = std::chrono::steady_clock;
  if (options_.wait_for_subscribers > 0) {
    const auto deadline =
        Clock::now() + std::chrono::duration<double>(options_.wait_timeout_s);
    auto all_matched = [&] {
      for (const auto& [id, o] : outputs_) {
        dds::PublicationMatchedStatus s;
        o.writer->get_publication_matched_status(s);
        if (s.current_count < options_.wait_for_subscribers) return false;
      }
      return true;
    };
    while (!all_matched()) {
      if (stop()) return {};
      if (Clock::now() > deadline) {
        throw std::runtime_error("play: not every topic had " +
                                 std::to_string(options_.wait_for_subscribers) +
                                 " subscribers within the wait timeout");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  if (options_.start_paused) {
    while (!(resume && resume())) {
      if (stop()) return {};
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  PlayResult result;
  // The first played message's log time: the offset counts from it.
  std::optional<std::uint64_t> first_log_time;
  for (const auto& [id, t] : first_log_time_) {
    if (outputs_.count(id) > 0 && (!first_log_time || t < *first_log_time)) {
      first_log_time = t;
    }
  }
  bool stopped = false;
  bool any_due = false;
  do {
    const auto start = Clock::now();
    reader_.ForEachMessage([&](const mcap::MessageView& m) {
      if (stopped) return;
      auto out = outputs_.find(m.channel_id);
      if (out == outputs_.end()) return;
      const std::optional<double> due_s = DueSeconds(
          *first_log_time, m.log_time, options_.start_offset_s, options_.rate);
      if (!due_s) return;
      any_due = true;
      const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(*due_s));
      while (Clock::now() < due) {
        if (stop()) {
          stopped = true;
          return;
        }
        std::this_thread::sleep_until(
            std::min(due, Clock::now() + std::chrono::milliseconds(50)));
      }
      services::RawPayloadType::type bytes(m.data.begin(), m.data.end());
      if (out->second.writer->write(&bytes)) {
        ++result.published;
        ++result.per_topic[out->second.topic];
      } else {
        ++result.refused;
      }
    });
    if (!stopped) {
      ++result.passes;
      if (options_.loop) {
        services::Log("pass " + std::to_string(result.passes) + " done");
      }
    }
    stopped = stopped || stop();
    // An offset past the end plays nothing: do not spin on it.
  } while (options_.loop && !stopped && any_due);
  for (const auto& [id, o] : outputs_) {
    if (o.reliable &&
        o.writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
            options_.ack_timeout_s)) != ReturnCode_t::RETCODE_OK) {
      result.all_acknowledged = false;
    }
  }
  return result;
}

}  // namespace tendril::cli
