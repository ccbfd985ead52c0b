// statistics_garbage_writer: publishes malformed samples on the statistics
// topics, under the real type names, to show that a monitor survives them.

#include <csignal>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/statistics/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/statistics/topic_names.hpp>
#include <string>
#include <thread>
#include <vector>

#include "observer_participant.h"
#include "typesPubSubTypes.h"

namespace {

namespace dds = eprosima::fastdds::dds;
namespace stats = eprosima::fastdds::statistics;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using Bytes = std::vector<uint8_t>;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

// A sample is its raw CDR payload, encapsulation header included. The first
// byte keys it, so each bad payload is an instance of its own and a keep-last
// history keeps them all.
class RawType : public dds::TopicDataType {
 public:
  explicit RawType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = 4096;
    m_isGetKeyDefined = true;  // The statistics types are keyed.
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const Bytes& b = *static_cast<Bytes*>(data);
    if (b.size() > payload->max_size) return false;
    if (!b.empty()) std::memcpy(payload->data, b.data(), b.size());
    payload->length = static_cast<uint32_t>(b.size());
    return true;
  }
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    static_cast<Bytes*>(data)->assign(payload->data,
                                      payload->data + payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] {
      return static_cast<uint32_t>(static_cast<Bytes*>(data)->size());
    };
  }
  void* createData() override { return new Bytes(); }
  void deleteData(void* data) override { delete static_cast<Bytes*>(data); }
  bool getKey(void* data, InstanceHandle_t* handle, bool) override {
    const Bytes& b = *static_cast<Bytes*>(data);
    *handle = InstanceHandle_t();
    handle->value[0] = 0x7e;
    for (size_t i = 0; i < b.size() && i < 15; ++i) {
      handle->value[i + 1] = b[i];
    }
    handle->value[15] ^= static_cast<uint8_t>(b.size());
    return true;
  }
};

void Append(Bytes* b, std::initializer_list<uint8_t> bytes) {
  b->insert(b->end(), bytes);
}
void AppendU32(Bytes* b, uint32_t v) {  // Little endian, as the header says.
  for (int i = 0; i < 4; ++i) b->push_back(static_cast<uint8_t>(v >> (8 * i)));
}

// Bad payloads for a type whose first field is a 16-byte GUID key, then
// strings (PhysicalData, DiscoveryTime) or numbers (the rest).
std::vector<Bytes> BadPayloads(uint8_t tag) {
  std::vector<Bytes> out;
  const Bytes cdr_le = {0x00, 0x01, 0x00, 0x00};
  Bytes guid(16, tag);
  out.push_back({});                             // empty
  out.push_back(cdr_le);                         // header only
  out.push_back({0xab, 0xcd, 0x00, 0x00, tag});  // unknown encapsulation
  Bytes b = cdr_le;                              // GUID, then a string
  b.insert(b.end(), guid.begin(), guid.end());   // claiming 4 GiB
  AppendU32(&b, 0xffffffffu);
  out.push_back(b);
  b = cdr_le;  // a string cut short
  b.insert(b.end(), guid.begin(), guid.end());
  AppendU32(&b, 10);
  Append(&b, {'a', 'b', 'c'});
  out.push_back(b);
  b = cdr_le;  // GUID cut short
  b.insert(b.end(), guid.begin(), guid.begin() + 7);
  out.push_back(b);
  b = cdr_le;  // Well formed but unprintable strings: printed escaped.
  b.insert(b.end(), guid.begin(), guid.end());
  for (int s = 0; s < 3; ++s) {
    AppendU32(&b, 5);
    Append(&b, {'\x1b', '[', 0xff, '\n', 0x00});
    while (b.size() % 4 != 0) b.push_back(0);
  }
  out.push_back(b);
  uint32_t x = 0x9e3779b9u ^ tag;  // Noise, the same every run.
  for (size_t len : {3u, 17u, 64u, 300u, 2000u}) {
    b = cdr_le;
    for (size_t i = 0; i < len; ++i) {
      x = x * 1664525u + 1013904223u;
      b.push_back(static_cast<uint8_t>(x >> 24));
    }
    out.push_back(b);
  }
  return out;
}

// Fast DDS declares a global ::dds (Topic.hpp), so the code that says
// dds:: lives in here, not in main.
int Run(int argc, char** argv) {
  int domain = -1;
  std::string profile = "tendril_participant_local";
  double duration_s = 10;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--domain" && i + 1 < argc) {
      domain = tendril::monitor::ParseDomain(argv[++i]);
      if (domain < 0) {
        std::fprintf(stderr, "--domain needs a domain id from 0 to 232\n");
        return 2;
      }
    } else if (a == "--profile" && i + 1 < argc) {
      profile = argv[++i];
    } else if (a == "--duration" && i + 1 < argc) {
      duration_s = std::atof(argv[++i]);
      if (!(duration_s > 0 && duration_s <= 3600)) {
        std::fprintf(stderr, "--duration needs seconds in (0, 3600]\n");
        return 2;
      }
    } else {
      std::fprintf(stderr,
                   "usage: statistics_garbage_writer [--domain N] "
                   "[--profile NAME] [--duration S]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);

  std::string error;
  dds::DomainParticipant* participant =
      tendril::monitor::CreateObserverParticipant(
          profile, domain, "tendril_statistics_garbage", &error);
  if (participant == nullptr) {
    std::fprintf(stderr, "statistics_garbage_writer: %s\n", error.c_str());
    return 2;
  }
  dds::Publisher* publisher =
      participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  struct Target {
    const char* topic;
    const char* type;
    // The largest payload a reader of the type accepts: its preallocated
    // history refuses a longer one before any deserializer sees it (and
    // Fast DDS logs "payload size ... larger than the history payload
    // size"), so longer garbage would test nothing of the monitor's.
    uint32_t max_payload;
  };
  const Target targets[] = {
      {stats::PHYSICAL_DATA_TOPIC,
       "eprosima::fastdds::statistics::PhysicalData",
       stats::PhysicalDataPubSubType().m_typeSize},
      {stats::DISCOVERY_TOPIC, "eprosima::fastdds::statistics::DiscoveryTime",
       stats::DiscoveryTimePubSubType().m_typeSize},
      {stats::PUBLICATION_THROUGHPUT_TOPIC,
       "eprosima::fastdds::statistics::EntityData",
       stats::EntityDataPubSubType().m_typeSize},
      {stats::HISTORY_LATENCY_TOPIC,
       "eprosima::fastdds::statistics::WriterReaderData",
       stats::WriterReaderDataPubSubType().m_typeSize},
  };
  // The statistics writers' own QoS, so that a monitor's readers match.
  dds::DataWriterQos wqos = stats::dds::STATISTICS_DATAWRITER_QOS;
  std::vector<dds::DataWriter*> writers;
  for (const Target& t : targets) {
    dds::TypeSupport type(new RawType(t.type));
    type.register_type(participant);
    dds::Topic* topic =
        participant->create_topic(t.topic, t.type, dds::TOPIC_QOS_DEFAULT);
    dds::DataWriter* w =
        topic == nullptr ? nullptr : publisher->create_datawriter(topic, wqos);
    if (w == nullptr) {
      std::fprintf(stderr, "statistics_garbage_writer: cannot write %s\n",
                   t.topic);
      participant->delete_contained_entities();
      dds::DomainParticipantFactory::get_instance()->delete_participant(
          participant);
      return 2;
    }
    writers.push_back(w);
  }

  // Again and again, so that a monitor that comes late gets them live too.
  int written = 0;
  const auto end =
      std::chrono::steady_clock::now() +
      std::chrono::milliseconds(static_cast<int>(duration_s * 1000));
  while (!g_stop && std::chrono::steady_clock::now() < end) {
    for (size_t i = 0; i < writers.size(); ++i) {
      for (Bytes& b : BadPayloads(static_cast<uint8_t>(0x10 + i))) {
        if (b.size() > targets[i].max_payload) continue;
        // write() answers bool in Fast DDS 2.9.
        if (writers[i]->write(&b)) ++written;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  std::printf("statistics_garbage_writer: wrote %d bad samples\n", written);
  participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(
      participant);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }
