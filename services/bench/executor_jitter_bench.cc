// Executor command period at 500 Hz, as another process sees it: feeds
// tendril-executor arm state (C0 of the scene, 200 Hz, so it streams and
// holds its setpoint) and listens to rt/tendril/arm/command. Prints, from
// 2 ms (or 1/--rate), the deviation of each period between consecutive
// commands twice: by the time each one arrived here (what a subscriber
// sees) and by the executor's own header stamps (its loop's timing).
// Plain Fast DDS with the XML profiles; each command is stamped in the DDS
// listener, so no worker-thread wake-up adds to the figures.
//
//   executor_jitter_bench --executor PATH --scene FILE [--count N]
//       [--rate HZ] [--local] [--domain D] [--baseline] [--beside]
//       [--realtime PRIO]
//
// Without --executor it listens to an executor that is already running.
// --baseline first runs, in this process, a bare loop that sleeps to the
// same absolute deadlines and does nothing else, the old way (sleep_until,
// default timer slack) and the executor's way (clock_nanosleep
// TIMER_ABSTIME, 1 ns slack): the floor the machine sets under any
// executor, and how late each wake-up comes. --realtime PRIO runs the
// executor with --realtime PRIO and the second bare loop under the same
// SCHED_FIFO priority (root or an RLIMIT_RTPRIO needed), and this
// process's own DDS threads (the subscriber) as well. --beside runs
// the executor's kind of bare loop (with --realtime, under its policy) in
// this process during the executor's measured window and prints the ratio
// of the two p99 deviations: the same load on both, at the same time.

#include <pthread.h>
#include <sched.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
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

#include "tendril/model/io/scene_loader.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/services/codec.h"
#include "tendril/services/rate_loop.h"
#include "tendril/services/topics.h"

extern char** environ;

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace msg = tendril::msg;
namespace services = tendril::services;
using eprosima::fastrtps::types::ReturnCode_t;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// One command as it arrived.
struct Arrival {
  std::uint64_t sequence;
  std::int64_t received_ns;  // steady_clock, here.
  std::int64_t stamp_ns;     // The executor's header stamp (system clock).
};

/// Takes every command in the DDS listener and stamps its arrival.
class CommandLog : public fdds::DataReaderListener {
 public:
  explicit CommandLog(size_t capacity) { arrivals_.reserve(capacity); }

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&cmd_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t now = SteadyNs();
      std::lock_guard<std::mutex> lock(mutex_);
      if (arrivals_.size() < arrivals_.capacity()) {
        arrivals_.push_back({cmd_.sequence_number(), now,
                             services::FromTimeMsg(cmd_.header().stamp())});
      }
    }
  }

  size_t size() {
    std::lock_guard<std::mutex> lock(mutex_);
    return arrivals_.size();
  }
  std::vector<Arrival> arrivals() {
    std::lock_guard<std::mutex> lock(mutex_);
    return arrivals_;
  }

 private:
  std::mutex mutex_;
  msg::ArmCommand cmd_;
  std::vector<Arrival> arrivals_;
};

/// Prints p50/p99/max of `us` (e.g. |period − nominal|) in microseconds.
/// The f-quantile (0 <= f <= 1) of sorted, non-empty `v`.
double Quantile(const std::vector<double>& v, double f) {
  return v[std::min(v.size() - 1, size_t(f * v.size()))];
}

void Report(const std::string& what, const char* quantity,
            std::vector<double> us) {
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  std::printf("%s: %s p50 %.1f us, p99 %.1f us, max %.1f us (%zu)\n",
              what.c_str(), quantity, Quantile(us, 0.5), Quantile(us, 0.99),
              us.back(), us.size());
}

/// What a bare periodic loop achieves: |period − nominal| and how late
/// each wake-up is after its deadline, in microseconds.
struct TimerFigures {
  std::vector<double> deviation_us;
  std::vector<double> lateness_us;
};

/// The bare timer floor: `count` periods of a loop that sleeps to absolute
/// deadlines and does nothing else, either as the executor did before
/// (std::this_thread::sleep_until, default 50 us timer slack) or as it does
/// now (clock_nanosleep TIMER_ABSTIME, 1 ns slack).
TimerFigures TimerFloor(int count, double rate, bool tuned, int fifo_priority) {
  if (tuned) prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  if (fifo_priority > 0) {
    // The executor's --realtime: the same policy, in this thread only.
    services::RateLoop::UseRealtimeScheduling(fifo_priority);
  }
  const std::int64_t period_ns = static_cast<std::int64_t>(1e9 / rate);
  TimerFigures f;
  std::int64_t deadline = SteadyNs() + period_ns, last = -1;
  for (int k = 0; k <= count && !g_stop.load(); ++k) {
    if (tuned) {
      const timespec ts{static_cast<time_t>(deadline / 1000000000),
                        static_cast<long>(deadline % 1000000000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) ==
             EINTR) {
      }
    } else {
      std::this_thread::sleep_until(std::chrono::steady_clock::time_point(
          std::chrono::nanoseconds(deadline)));
    }
    const std::int64_t now = SteadyNs();
    f.lateness_us.push_back(1e-3 * double(now - deadline));
    if (last >= 0) {
      f.deviation_us.push_back(std::abs(1e-3 * double(now - last - period_ns)));
    }
    last = now;
    deadline += period_ns;
  }
  if (tuned) prctl(PR_SET_TIMERSLACK, 0UL, 0UL, 0UL, 0UL);  // The default.
  if (fifo_priority > 0) {
    const sched_param normal{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  }
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  std::string executor_path, scene_path, domain_arg;
  int count = 5000;
  double rate = 500.0;
  bool local = false, baseline = false, beside = false;
  int realtime = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--executor" && i + 1 < argc) {
      executor_path = argv[++i];
    } else if (a == "--scene" && i + 1 < argc) {
      scene_path = argv[++i];
    } else if (a == "--count" && i + 1 < argc) {
      count = std::atoi(argv[++i]);
    } else if (a == "--rate" && i + 1 < argc) {
      rate = std::atof(argv[++i]);
    } else if (a == "--domain" && i + 1 < argc) {
      domain_arg = argv[++i];
    } else if (a == "--local") {
      local = true;
    } else if (a == "--baseline") {
      baseline = true;
    } else if (a == "--beside") {
      beside = true;
    } else if (a == "--realtime" && i + 1 < argc) {
      realtime = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: executor_jitter_bench --executor PATH --scene "
                   "FILE [--count N] [--rate HZ] [--local] [--domain D] "
                   "[--baseline] [--beside] [--realtime PRIO]\n");
      return 2;
    }
  }
  if (scene_path.empty() || count < 2 || rate <= 0.0) {
    std::fprintf(stderr, "executor_jitter_bench: --scene FILE is required\n");
    return 2;
  }
  tendril::planner::Scene scene;
  try {
    scene = tendril::planner::LoadScene(scene_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "executor_jitter_bench: %s\n", e.what());
    return 2;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  if (baseline) {
    std::printf(
        "bare absolute-deadline loop in this process (nominal %.0f us)\n",
        1e6 / rate);
    for (bool tuned : {false, true}) {
      TimerFigures f;
      try {
        f = TimerFloor(count, rate, tuned, tuned ? realtime : 0);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "executor_jitter_bench: %s\n", e.what());
        return 2;
      }
      const std::string what =
          !tuned         ? "  sleep_until, default 50 us slack"
          : realtime > 0 ? "  clock_nanosleep TIMER_ABSTIME, 1 ns slack, "
                           "SCHED_FIFO " +
                               std::to_string(realtime)
                         : "  clock_nanosleep TIMER_ABSTIME, 1 ns slack";
      Report(what, "|deviation|", f.deviation_us);
      Report(what, "lateness", f.lateness_us);
    }
    std::fflush(stdout);
  }

  if (realtime > 0) {
    // The subscriber too, as an arm driver would run: its DDS threads
    // (started below) inherit the policy.
    try {
      services::RateLoop::UseRealtimeScheduling(realtime);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "executor_jitter_bench: %s\n", e.what());
      return 2;
    }
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") == nullptr &&
      factory->load_XML_profiles_file(
          std::string(TENDRIL_SOURCE_DIR) +
          "/deploy/profiles/tendril_profiles.xml") !=
          ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "executor_jitter_bench: cannot load the profiles\n");
    return 2;
  }
  const std::string profile =
      local ? "tendril_participant_local" : "tendril_participant";
  int domain = domain_arg.empty() ? -1 : std::atoi(domain_arg.c_str());
  if (domain < 0) {
    if (const char* env = std::getenv("TENDRIL_DOMAIN_ID")) {
      domain = std::atoi(env);
    }
  }
  fdds::DomainParticipant* participant =
      domain >= 0 ? factory->create_participant_with_profile(domain, profile)
                  : factory->create_participant_with_profile(profile);
  if (participant == nullptr) return 1;
  fdds::TypeSupport state_type(new msg::ArmStatePubSubType());
  fdds::TypeSupport command_type(new msg::ArmCommandPubSubType());
  state_type.register_type(participant);
  command_type.register_type(participant);
  fdds::Topic* state_topic = participant->create_topic(
      services::topics::kArmState.name, state_type.get_type_name(),
      fdds::TOPIC_QOS_DEFAULT);
  fdds::Topic* command_topic = participant->create_topic(
      services::topics::kArmCommand.name, command_type.get_type_name(),
      fdds::TOPIC_QOS_DEFAULT);
  fdds::Publisher* publisher =
      participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* subscriber =
      participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataWriter* state_writer =
      publisher->create_datawriter_with_profile(state_topic, "sensor_writer");
  // Half a second of warm-up is dropped from the figures.
  const int warmup = static_cast<int>(rate / 2);
  CommandLog log(static_cast<size_t>(count + warmup + 1));
  fdds::DataReader* command_reader = subscriber->create_datareader_with_profile(
      command_topic, "command_reader", &log,
      fdds::StatusMask::data_available());
  if (state_writer == nullptr || command_reader == nullptr) return 1;

  // Arm state at 200 Hz from its own thread: C0, never stale.
  std::atomic<bool> feeding{true};
  std::thread feeder([&] {
    msg::ArmState state;
    state.header().frame_id("arm");
    state.measured(services::ToMsg(scene.initial));
    state.insertion(0.0);
    auto next = std::chrono::steady_clock::now();
    while (feeding.load()) {
      state.header().stamp(services::ToTimeMsg(
          std::chrono::duration_cast<std::chrono::nanoseconds>(
              std::chrono::system_clock::now().time_since_epoch())
              .count()));
      state_writer->write(&state);
      next += std::chrono::milliseconds(5);
      std::this_thread::sleep_until(next);
    }
  });

  pid_t child = -1;
  if (!executor_path.empty()) {
    std::vector<std::string> args = {executor_path, "--scene", scene_path,
                                     "--rate", std::to_string(rate)};
    if (local) args.push_back("--local");
    if (realtime > 0) {
      args.push_back("--realtime");
      args.push_back(std::to_string(realtime));
    }
    if (domain >= 0) {
      args.push_back("--domain");
      args.push_back(std::to_string(domain));
    }
    std::vector<char*> cargs;
    for (auto& s : args) cargs.push_back(s.data());
    cargs.push_back(nullptr);
    if (posix_spawn(&child, executor_path.c_str(), nullptr, nullptr,
                    cargs.data(), environ) != 0) {
      std::fprintf(stderr, "executor_jitter_bench: cannot start %s\n",
                   executor_path.c_str());
      child = -1;
      g_stop.store(true);
    }
  }
  const size_t wanted = static_cast<size_t>(count + warmup + 1);
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::seconds(30) +
                        std::chrono::duration<double>(wanted / rate);
  // --beside: the bare loop runs in this process while the executor's
  // commands are counted, so both see the same load at the same time.
  TimerFigures beside_figures;
  std::string beside_error;
  std::thread beside_loop;
  while (!g_stop.load() && log.size() < wanted &&
         std::chrono::steady_clock::now() < deadline) {
    if (beside && !beside_loop.joinable() &&
        log.size() > static_cast<size_t>(warmup)) {
      beside_loop = std::thread([&] {
        try {
          beside_figures = TimerFloor(count, rate, true, realtime);
        } catch (const std::exception& e) {
          beside_error = e.what();
        }
      });
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (beside_loop.joinable()) beside_loop.join();
  command_reader->set_listener(nullptr);
  feeding.store(false);
  feeder.join();
  if (child > 0) {
    kill(child, SIGTERM);
    int status = 0;
    waitpid(child, &status, 0);
  }

  const std::vector<Arrival> all = log.arrivals();
  int rc = 0;
  if (all.size() <= static_cast<size_t>(warmup) + 1) {
    std::fprintf(stderr, "executor_jitter_bench: %zu commands received\n",
                 all.size());
    rc = 1;
  } else {
    const double nominal_us = 1e6 / rate;
    std::vector<double> received_dev, stamped_dev;
    std::uint64_t gaps = 0;
    for (size_t k = warmup + 1; k < all.size(); ++k) {
      const Arrival& a = all[k - 1];
      const Arrival& b = all[k];
      if (b.sequence != a.sequence + 1) {
        ++gaps;
        continue;
      }
      received_dev.push_back(
          std::abs(1e-3 * double(b.received_ns - a.received_ns) - nominal_us));
      stamped_dev.push_back(
          std::abs(1e-3 * double(b.stamp_ns - a.stamp_ns) - nominal_us));
    }
    std::printf(
        "executor command period (nominal %.0f us), %zu commands, %llu "
        "sequence gaps\n",
        nominal_us, all.size() - warmup, (unsigned long long)gaps);
    Report("  as received by a subscriber", "|deviation|", received_dev);
    Report("  by the executor's own stamps", "|deviation|", stamped_dev);
    if (beside) {
      if (!beside_error.empty() || beside_figures.deviation_us.size() < 2) {
        std::fprintf(stderr, "executor_jitter_bench: no bare loop beside: %s\n",
                     beside_error.c_str());
        rc = 1;
      } else {
        Report(realtime > 0 ? "  bare loop beside it, SCHED_FIFO " +
                                  std::to_string(realtime)
                            : std::string("  bare loop beside it"),
               "|deviation|", beside_figures.deviation_us);
        auto p99 = [](std::vector<double> v) {
          std::sort(v.begin(), v.end());
          return Quantile(v, 0.99);
        };
        std::printf(
            "  p99 ratio, executor's own stamps / bare loop beside it: %.2f\n",
            p99(stamped_dev) / p99(beside_figures.deviation_us));
      }
    }
  }
  subscriber->delete_datareader(command_reader);
  publisher->delete_datawriter(state_writer);
  participant->delete_subscriber(subscriber);
  participant->delete_publisher(publisher);
  participant->delete_topic(command_topic);
  participant->delete_topic(state_topic);
  factory->delete_participant(participant);
  return rc;
}
