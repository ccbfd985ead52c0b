// Knot latency with plain Fast DDS (no Tendril Node/Reader/Writer): the
// same KnotConfiguration sample, topic and XML profiles as
// knot_latency_bench, so the wrapper's overhead is a ratio from one run.
// The receiver wakes one of four ways:
//
//   listener  takes in on_data_available, on the transport's own thread
//   cv        the listener notifies a condition variable, a worker takes
//             (what the Tendril Reader did)
//   waitset   a worker blocks in a WaitSet on the data-available condition
//   spin      a worker busy-polls take_next_sample (the upper bound)
//
//   raw_knot_latency_bench sub [--wait MODE] [--count N] [--local]
//       [--domain D] [--participant PROFILE] [--pin-worker CPU] &
//   raw_knot_latency_bench pub [--count N] [--period-us P] [--local] ...
//
// --pin-worker CPU pins the worker thread (cv, waitset, spin) to one CPU:
// with spin on the CPU the DDS threads do not use, the sample is seen the
// moment the transport's thread has stored it.
//
// The publisher also prints how long write() took (p50/p99).
//
// --plain on|off (both sides) sends a bounded, plain 1 KB struct of the
// bench's own instead of KnotConfiguration, with Fast DDS data sharing on
// (the writer's history in shared memory, no transport; needs a bounded
// type and a preallocated history, which KnotConfiguration's sequences and
// the profile's DYNAMIC_REUSABLE rule out) or off: what the knot path
// would gain from a bounded knot type.

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/services/codec.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
namespace msg = tendril::msg;
namespace planner = tendril::planner;
namespace services = tendril::services;
constexpr const char* kTopic = "rt/tendril/bench/knots";
constexpr const char* kPlainTopic = "rt/tendril/bench/plain_knots";

/// The --plain sample: fixed size, no pointers, the stamp first.
struct PlainKnot {
  std::int64_t stamp_ns = 0;
  std::int32_t index = 0;
  std::uint8_t body[1012] = {};
};

/// PlainKnot as a bounded, plain, unkeyed type (CDR little endian: the
/// encapsulation header, then the struct's bytes).
class PlainKnotType : public fdds::TopicDataType {
 public:
  PlainKnotType() {
    setName("tendril::bench::PlainKnot");
    m_typeSize = sizeof(PlainKnot) + 4;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data,
                 eprosima::fastrtps::rtps::SerializedPayload_t* p) override {
    p->data[0] = 0x00;
    p->data[1] = 0x01;  // CDR_LE
    p->data[2] = p->data[3] = 0;
    std::memcpy(p->data + 4, data, sizeof(PlainKnot));
    p->length = sizeof(PlainKnot) + 4;
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* p,
                   void* data) override {
    if (p->length < sizeof(PlainKnot) + 4) return false;
    std::memcpy(data, p->data + 4, sizeof(PlainKnot));
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void*) override {
    return [] { return static_cast<std::uint32_t>(sizeof(PlainKnot) + 4); };
  }
  void* createData() override { return new PlainKnot(); }
  void deleteData(void* data) override { delete static_cast<PlainKnot*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*,
              bool) override {
    return false;
  }
  bool is_bounded() const override { return true; }
  bool is_plain() const override { return true; }
};

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void Report(const char* what, std::vector<double> us) {
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  auto q = [&](double f) {
    return us[std::min(us.size() - 1, size_t(f * us.size()))];
  };
  std::printf("%s over %zu samples: p50 %.1f us, p90 %.1f us, p99 %.1f us\n",
              what, us.size(), q(0.5), q(0.9), q(0.99));
}

/// Collects latencies from whichever thread takes the samples.
class Receiver : public fdds::DataReaderListener {
 public:
  Receiver(const std::string& mode, int count) : mode_(mode), count_(count) {
    us_.reserve(count);
  }

  void on_data_available(fdds::DataReader* reader) override {
    if (mode_ == "listener") {
      TakeAll(reader);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++generation_;
    }
    cv_.notify_all();
  }

  /// Takes every waiting sample; records receive − send for each.
  void TakeAll(fdds::DataReader* reader) {
    fdds::SampleInfo info;
    void* sample = plain_ ? static_cast<void*>(&plain_sample_)
                          : static_cast<void*>(&sample_);
    while (reader->take_next_sample(sample, &info) ==
           ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t now = SteadyNs();
      const std::int64_t sent =
          plain_ ? plain_sample_.stamp_ns
                 : services::FromTimeMsg(sample_.header().stamp());
      us_.push_back(1e-3 * double(now - sent));
      received_.fetch_add(1);
    }
  }
  void set_plain(bool plain) { plain_ = plain; }

  /// Runs the worker loop of mode cv, waitset or spin until count samples.
  void Work(fdds::DataReader* reader, const std::atomic<bool>& stop) {
    if (mode_ == "spin") {
      while (received_.load() < count_ && !stop.load()) TakeAll(reader);
    } else if (mode_ == "cv") {
      std::uint64_t seen = 0;
      while (received_.load() < count_ && !stop.load()) {
        {
          std::unique_lock<std::mutex> lock(mutex_);
          cv_.wait_for(lock, std::chrono::milliseconds(100),
                       [&] { return generation_ != seen; });
          seen = generation_;
        }
        TakeAll(reader);
      }
    } else if (mode_ == "waitset") {
      fdds::StatusCondition& condition = reader->get_statuscondition();
      condition.set_enabled_statuses(fdds::StatusMask::data_available());
      fdds::WaitSet waitset;
      waitset.attach_condition(condition);
      fdds::ConditionSeq active;
      while (received_.load() < count_ && !stop.load()) {
        waitset.wait(active, eprosima::fastrtps::Duration_t(0, 100000000));
        TakeAll(reader);
      }
    }
  }

  int received() const { return received_.load(); }
  const std::vector<double>& us() const { return us_; }

 private:
  const std::string mode_;
  const int count_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t generation_ = 0;
  std::atomic<int> received_{0};
  msg::KnotConfiguration sample_;
  bool plain_ = false;
  PlainKnot plain_sample_;
  std::vector<double> us_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: raw_knot_latency_bench pub|sub [--wait "
                 "listener|cv|waitset|spin] [--count N] [--period-us P] "
                 "[--local] [--domain D] [--participant PROFILE] "
                 "[--pin-worker CPU] [--plain on|off]\n");
    return 2;
  }
  const std::string mode = argv[1];
  std::string wait = "listener", participant_profile = "tendril_participant";
  int count = 2000, period_us = 2000, domain = 0, worker_cpu = -1;
  std::string plain;  // "", "on" or "off"
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--count" && i + 1 < argc) {
      count = std::atoi(argv[++i]);
    } else if (a == "--period-us" && i + 1 < argc) {
      period_us = std::atoi(argv[++i]);
    } else if (a == "--wait" && i + 1 < argc) {
      wait = argv[++i];
    } else if (a == "--domain" && i + 1 < argc) {
      domain = std::atoi(argv[++i]);
    } else if (a == "--local") {
      participant_profile = "tendril_participant_local";
    } else if (a == "--participant" && i + 1 < argc) {
      participant_profile = argv[++i];
    } else if (a == "--pin-worker" && i + 1 < argc) {
      worker_cpu = std::atoi(argv[++i]);
    } else if (a == "--plain" && i + 1 < argc) {
      plain = argv[++i];
    } else {
      std::fprintf(stderr, "bad argument %s\n", a.c_str());
      return 2;
    }
  }
  if (!plain.empty() && plain != "on" && plain != "off") {
    std::fprintf(stderr, "--plain takes on or off, not %s\n", plain.c_str());
    return 2;
  }
  if (wait != "listener" && wait != "cv" && wait != "waitset" &&
      wait != "spin") {
    std::fprintf(stderr, "unknown --wait %s\n", wait.c_str());
    return 2;
  }
  if (std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") == nullptr) {
    std::fprintf(stderr, "set FASTRTPS_DEFAULT_PROFILES_FILE\n");
    return 2;
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant =
      factory->create_participant_with_profile(domain, participant_profile);
  if (participant == nullptr) return 1;
  fdds::TypeSupport type(plain.empty()
                             ? static_cast<fdds::TopicDataType*>(
                                   new msg::KnotConfigurationPubSubType())
                             : new PlainKnotType());
  type.register_type(participant);
  fdds::Topic* topic =
      participant->create_topic(plain.empty() ? kTopic : kPlainTopic,
                                type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  // --plain: the knot profiles' QoS with a preallocated history, data
  // sharing on or off (ON fails the writer's creation if it cannot be).
  auto plain_qos = [&](auto qos) {
    qos.endpoint().history_memory_policy =
        eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    qos.resource_limits().max_samples = count + 16;
    qos.resource_limits().max_samples_per_instance = count + 16;
    qos.resource_limits().allocated_samples = count + 16;
    if (plain == "on") {
      qos.data_sharing().on("");
    } else {
      qos.data_sharing().off();
    }
    return qos;
  };
  int rc = 0;
  if (mode == "pub") {
    fdds::Publisher* publisher =
        participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::DataWriter* writer = nullptr;
    if (plain.empty()) {
      writer = publisher->create_datawriter_with_profile(topic, "knot_writer");
    } else {
      fdds::DataWriterQos qos;
      publisher->get_datawriter_qos_from_profile("knot_writer", qos);
      writer = publisher->create_datawriter(topic, plain_qos(qos));
    }
    if (writer == nullptr) {
      std::fprintf(stderr, "cannot create the writer\n");
      return 1;
    }
    fdds::PublicationMatchedStatus matched;
    do {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      writer->get_publication_matched_status(matched);
    } while (matched.current_count == 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    planner::PlannedKnot knot;
    knot.C.assign(4, {0.1, 2.0, 0.1});  // As knot_latency_bench: about 1 KB.
    for (int k = 0; k < 6; ++k) {
      knot.contacts.push_back(
          {k % 4, 0.05, {0.1, 0.2, 0.3}, {0, 0, 1}, {0.1, 0.2, 0.31}, 0.002});
    }
    msg::KnotConfiguration m = services::ToMsg(knot, 1, {});
    PlainKnot pm;
    std::printf("serialized size %zu bytes\n",
                plain.empty()
                    ? msg::KnotConfiguration::getCdrSerializedSize(m) + 4
                    : sizeof(PlainKnot) + 4);
    std::vector<double> write_us;
    for (int i = 0; i < count; ++i) {
      m.index(i);
      pm.index = i;
      const std::int64_t t0 = SteadyNs();
      m.header().stamp(services::ToTimeMsg(t0));
      pm.stamp_ns = t0;
      writer->write(plain.empty() ? static_cast<void*>(&m)
                                  : static_cast<void*>(&pm));
      write_us.push_back(1e-3 * double(SteadyNs() - t0));
      std::this_thread::sleep_for(std::chrono::microseconds(period_us));
    }
    Report("write() duration", write_us);
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    publisher->delete_datawriter(writer);
    participant->delete_publisher(publisher);
  } else {
    fdds::Subscriber* subscriber =
        participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    Receiver receiver(wait, count);
    receiver.set_plain(!plain.empty());
    const bool listens = wait == "listener" || wait == "cv";
    fdds::DataReader* reader = nullptr;
    if (plain.empty()) {
      reader = subscriber->create_datareader_with_profile(
          topic, "knot_reader", listens ? &receiver : nullptr,
          listens ? fdds::StatusMask::data_available()
                  : fdds::StatusMask::none());
    } else {
      fdds::DataReaderQos qos;
      subscriber->get_datareader_qos_from_profile("knot_reader", qos);
      reader = subscriber->create_datareader(
          topic, plain_qos(qos), listens ? &receiver : nullptr,
          listens ? fdds::StatusMask::data_available()
                  : fdds::StatusMask::none());
    }
    if (reader == nullptr) {
      std::fprintf(stderr, "cannot create the reader\n");
      return 1;
    }
    std::atomic<bool> stop{false};
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(count * 2 + 30000);
    if (wait == "listener") {
      while (receiver.received() < count &&
             std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    } else {
      std::thread watchdog([&] {
        while (receiver.received() < count && !stop.load()) {
          if (std::chrono::steady_clock::now() > deadline) stop.store(true);
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      });
      if (worker_cpu >= 0) {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(worker_cpu, &set);
        sched_setaffinity(0, sizeof(set), &set);
      }
      receiver.Work(reader, stop);
      stop.store(true);
      watchdog.join();
    }
    // The listener may still run: detach it before reading the figures.
    reader->set_listener(nullptr);
    Report(("raw knot latency (" + wait +
            (plain.empty() ? "" : ", plain, data sharing " + plain) + ")")
               .c_str(),
           receiver.us());
    rc = receiver.received() > 0 ? 0 : 1;
    subscriber->delete_datareader(reader);
    participant->delete_subscriber(subscriber);
  }
  participant->delete_topic(topic);
  factory->delete_participant(participant);
  return rc;
}
