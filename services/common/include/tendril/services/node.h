#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tendril/services/arg_parser.h"
#include "tendril/services/clock.h"
#include "tendril/services/stop_signal.h"
#include "tendril/services/topics.h"

namespace tendril::services {

/// How a service joins the DDS domain; every field has a default.
struct NodeOptions {
  /// The participant profile of the XML files (tendril_participant: shared
  /// memory and UDPv4; tendril_participant_local: nothing off the machine;
  /// tendril_participant_unicast and tendril_participant_ds_client from the
  /// files of TENDRIL_PARTICIPANT_PROFILES, see docs/deployment.md).
  std::string participant_profile = "tendril_participant";
  /// Non-empty: DDS Security on, with the files deploy/pki.sh wrote in
  /// this directory for `identity` (checked before the participant is
  /// created; see security_files.h).
  std::string security_dir;
  /// The security identity (a subdirectory of security_dir); empty: the
  /// node's name without its "tendril-" prefix (tendril-sim: sim).
  std::string identity;
  /// −1: the TENDRIL_DOMAIN_ID environment variable, else the profile's.
  int domain_id = -1;
  /// Optional discovery listener (callbacks run on DDS threads: keep them
  /// light). Not owned; must outlive the Node.
  eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr;
};

/// The DDS Security identity a node named `name` uses: options.identity,
/// else the name without its "tendril-" prefix (tendril-sim: sim).
std::string SecurityIdentity(const std::string& name,
                             const NodeOptions& options);

/// A participant as every Tendril program makes one: the QoS profiles loaded
/// (FASTRTPS_DEFAULT_PROFILES_FILE, else TENDRIL_PROFILES or the project's
/// file, plus TENDRIL_PARTICIPANT_PROFILES), the domain resolved, an unused
/// shared-memory participant id, and DDS Security when asked for. For
/// programs that need a bare participant (the recorder); services use Node.
/// Throws std::runtime_error naming `name` and what failed.
eprosima::fastdds::dds::DomainParticipant* CreateParticipant(
    const std::string& name, const NodeOptions& options,
    const eprosima::fastdds::dds::StatusMask& mask =
        eprosima::fastdds::dds::StatusMask::all());

/// A typed data writer owned by a Node.
template <class T>
class Writer {
 public:
  Writer() = default;
  explicit Writer(eprosima::fastdds::dds::DataWriter* w) : writer_(w) {}
  /// Publishes one sample; false when DDS refused it.
  bool Write(const T& sample) const {
    return writer_ != nullptr && writer_->write(const_cast<T*>(&sample));
  }
  /// Waits until every matched reliable reader acknowledged what was
  /// written (before deleting the writer, so the last sample is not lost);
  /// false on timeout.
  bool WaitForAcknowledgments(double timeout_s) const {
    return writer_ != nullptr &&
           writer_->wait_for_acknowledgments(
               eprosima::fastrtps::Duration_t(timeout_s)) ==
               eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  /// Readers currently matched.
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    if (writer_ == nullptr ||
        writer_->get_publication_matched_status(s) !=
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      return 0;
    }
    return s.current_count;
  }

 private:
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

/// Wakes a waiting worker thread when data arrives. The DDS callback only
/// bumps a counter and notifies: no work happens on DDS threads.
class DataSignal : public eprosima::fastdds::dds::DataReaderListener {
 public:
  void on_data_available(eprosima::fastdds::dds::DataReader*) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++generation_;
    }
    cv_.notify_all();
  }
  std::uint64_t generation() {
    std::lock_guard<std::mutex> lock(mutex_);
    return generation_;
  }
  /// Waits until the generation differs from `seen` or the timeout passes.
  void WaitPast(std::uint64_t seen, double timeout_s) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                 [&] { return generation_ != seen; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t generation_ = 0;
};

/// The generated type support with a deserializer that never throws: a
/// payload that does not decode (a bad encapsulation, a body cut short) is
/// reported and refused, so DDS drops it instead of throwing out of take()
/// with the sample still queued.
template <class PubSubType>
class SafePubSubType : public PubSubType {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload,
                   void* data) override {
    try {
      return PubSubType::deserialize(payload, data);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "dropped a sample of %s that does not decode: %s\n",
                   this->getName(), e.what());
      return false;
    }
  }
};

/// A typed data reader owned by a Node; read it from a worker thread.
template <class T>
class Reader {
 public:
  Reader() = default;
  Reader(eprosima::fastdds::dds::DataReader* r, DataSignal* signal)
      : reader_(r), signal_(signal) {}
  /// Takes the next valid sample, waiting up to timeout_s; false when none.
  bool Take(T* sample, double timeout_s = 0.0) const {
    if (reader_ == nullptr) return false;
    const std::uint64_t seen = signal_ != nullptr ? signal_->generation() : 0;
    if (TakeNow(sample)) return true;
    if (timeout_s <= 0.0 || signal_ == nullptr) return false;
    signal_->WaitPast(seen, timeout_s);
    return TakeNow(sample);
  }
  /// Takes every waiting sample and keeps the newest; false when none.
  bool TakeNewest(T* sample) const {
    bool any = false;
    T next;
    while (Take(&next)) {
      *sample = std::move(next);
      any = true;
    }
    return any;
  }

 private:
  bool TakeNow(T* sample) const {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(sample, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) return true;
    }
    return false;
  }

  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  DataSignal* signal_ = nullptr;
};

/// One service's DDS participant with its topics, writers and readers.
///
/// QoS comes only from the XML profiles (FASTRTPS_DEFAULT_PROFILES_FILE, or
/// TENDRIL_PROFILES, default deploy/profiles/tendril_profiles.xml of the
/// source tree), then the participant profiles of every file listed in
/// TENDRIL_PARTICIPANT_PROFILES (separated by ':'). With
/// NodeOptions::security_dir the security files are checked first and the
/// participant gets the DDS Security properties of its identity. Entities
/// are deleted in reverse order of creation.
class Node {
 public:
  /// Joins the domain. Throws std::runtime_error saying what failed.
  Node(const std::string& name, const NodeOptions& options = {});
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// A writer of `topic` with QoS profile `profile` (e.g. "knot_writer").
  template <class PubSubType>
  Writer<typename PubSubType::type> MakeWriter(const std::string& topic,
                                               const std::string& profile) {
    return Writer<typename PubSubType::type>(
        CreateWriter(Topic<PubSubType>(topic), profile));
  }

  /// A reader of `topic` with QoS profile `profile`.
  template <class PubSubType>
  Reader<typename PubSubType::type> MakeReader(const std::string& topic,
                                               const std::string& profile) {
    signals_.push_back(std::make_unique<DataSignal>());
    return Reader<typename PubSubType::type>(
        CreateReader(Topic<PubSubType>(topic), profile, signals_.back().get()),
        signals_.back().get());
  }

  /// A writer of a topic of the table (topics.h), with its writer profile.
  template <class PubSubType>
  Writer<typename PubSubType::type> MakeWriter(const TopicSpec& topic) {
    return MakeWriter<PubSubType>(topic.name, topic.writer_profile);
  }
  /// A reader of a topic of the table (topics.h), with its reader profile.
  template <class PubSubType>
  Reader<typename PubSubType::type> MakeReader(const TopicSpec& topic) {
    return MakeReader<PubSubType>(topic.name, topic.reader_profile);
  }

  int domain_id() const { return domain_id_; }

 private:
  template <class PubSubType>
  eprosima::fastdds::dds::Topic* Topic(const std::string& name) {
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    eprosima::fastdds::dds::TypeSupport type(new SafePubSubType<PubSubType>());
    return CreateTopic(name, type);
  }
  eprosima::fastdds::dds::Topic* CreateTopic(
      const std::string& name, eprosima::fastdds::dds::TypeSupport type);
  eprosima::fastdds::dds::DataWriter* CreateWriter(
      eprosima::fastdds::dds::Topic* topic, const std::string& profile);
  eprosima::fastdds::dds::DataReader* CreateReader(
      eprosima::fastdds::dds::Topic* topic, const std::string& profile,
      DataSignal* signal);

  std::string name_;
  int domain_id_ = 0;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::vector<eprosima::fastdds::dds::Topic*> topic_order_;
  std::vector<eprosima::fastdds::dds::DataWriter*> writers_;
  std::vector<eprosima::fastdds::dds::DataReader*> readers_;
  // Outlive the readers they listen to (deleted after them).
  std::vector<std::unique_ptr<DataSignal>> signals_;
};

/// The command-line options every service shares, for an ArgParser:
/// `--local` (the tendril_participant_local profile: traffic stays on this
/// machine), `--profile NAME` (a participant profile; default the
/// TENDRIL_PARTICIPANT environment variable, else tendril_participant),
/// `--domain N` (0 … 232), `--security DIR` (DDS Security with the files of
/// deploy/pki.sh; default the TENDRIL_SECURITY environment variable) and
/// `--identity NAME` (whose files in DIR; default TENDRIL_IDENTITY, else
/// the service's own).
struct NodeArgs {
  bool local = false;
  long domain = -1;
  std::string profile;
  std::string security;
  std::string identity;
  /// Declares the options on `parser` (which must outlive no NodeArgs).
  void AddTo(ArgParser* parser);
  /// The node options they ask for. Throws std::invalid_argument when
  /// --local and --profile are both given.
  NodeOptions options() const;
};

}  // namespace tendril::services
