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

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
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
    while (reader->take_next_sample(&sample_, &info) ==
           ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t now = SteadyNs();
      us_.push_back(
          1e-3 * double(now - services::FromTimeMsg(sample_.header().stamp())));
      received_.fetch_add(1);
    }
  }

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
  std::vector<double> us_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: raw_knot_latency_bench pub|sub [--wait "
                 "listener|cv|waitset|spin] [--count N] [--period-us P] "
                 "[--local] [--domain D] [--participant PROFILE] "
                 "[--pin-worker CPU]\n");
    return 2;
  }
  const std::string mode = argv[1];
  std::string wait = "listener", participant_profile = "tendril_participant";
  int count = 2000, period_us = 2000, domain = 0, worker_cpu = -1;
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
    } else {
      std::fprintf(stderr, "bad argument %s\n", a.c_str());
      return 2;
    }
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
  fdds::TypeSupport type(new msg::KnotConfigurationPubSubType());
  type.register_type(participant);
  fdds::Topic* topic = participant->create_topic(kTopic, type.get_type_name(),
                                                 fdds::TOPIC_QOS_DEFAULT);
  int rc = 0;
  if (mode == "pub") {
    fdds::Publisher* publisher =
        participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::DataWriter* writer =
        publisher->create_datawriter_with_profile(topic, "knot_writer");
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
    std::printf("serialized size %zu bytes\n",
                msg::KnotConfiguration::getCdrSerializedSize(m) + 4);
    std::vector<double> write_us;
    for (int i = 0; i < count; ++i) {
      m.index(i);
      const std::int64_t t0 = SteadyNs();
      m.header().stamp(services::ToTimeMsg(t0));
      writer->write(&m);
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
    const bool listens = wait == "listener" || wait == "cv";
    fdds::DataReader* reader = subscriber->create_datareader_with_profile(
        topic, "knot_reader", listens ? &receiver : nullptr,
        listens ? fdds::StatusMask::data_available()
                : fdds::StatusMask::none());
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
    Report(("raw knot latency (" + wait + ")").c_str(), receiver.us());
    rc = receiver.received() > 0 ? 0 : 1;
    subscriber->delete_datareader(reader);
    participant->delete_subscriber(subscriber);
  }
  participant->delete_topic(topic);
  factory->delete_participant(participant);
  return rc;
}
