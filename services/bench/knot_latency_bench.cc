// Knot latency across processes: one process publishes KnotConfiguration
// samples (stamped with the send time) on the knot topic with the knot QoS
// profiles; another takes them and measures receive − send on the same
// machine's clock. Prints p50/p90/p99 in microseconds.
//
//   knot_latency_bench sub [--count N] [--local] &
//   knot_latency_bench pub [--count N] [--period-us P] [--local]
//
// --topic NAME (default rt/tendril/bench/knots; with --security, a topic
// the identities may use, e.g. rt/tendril/planner/knots with --identity
// planner / executor), --writer-profile and --reader-profile (default
// knot_writer / knot_reader) pick other QoS profiles of the XML files.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/codec.h"
#include "tendril/services/node.h"

namespace {

using namespace tendril;
constexpr const char* kTopic = "rt/tendril/bench/knots";

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: knot_latency_bench pub|sub [--count N] "
                 "[--period-us P] [--local]\n");
    return 2;
  }
  const std::string mode = argv[1];
  long count = 2000, period_us = 2000;
  std::string topic = kTopic;
  std::string writer_profile = "knot_writer", reader_profile = "knot_reader";
  services::NodeArgs node_args;
  services::ArgParser args(
      "knot_latency_bench",
      "usage: knot_latency_bench pub|sub [--count N] [--period-us P] "
      "[--topic NAME] [--writer-profile P] [--reader-profile P] [--local] "
      "[--domain N] [--security DIR --identity NAME]\n");
  args.Integer("--count", &count, 1, 100000000);
  args.Integer("--period-us", &period_us, 1, 10000000);
  args.Text("--topic", &topic);
  args.Text("--writer-profile", &writer_profile);
  args.Text("--reader-profile", &reader_profile);
  node_args.AddTo(&args);
  if (auto code = args.ParseOrExitCode(argc, argv, 2)) return *code;
  const services::NodeOptions options = node_args.options();
  services::InstallStopSignals();
  services::Node node("knot_latency_bench", options);
  if (mode == "pub") {
    auto writer = node.MakeWriter<msg::KnotConfigurationPubSubType>(
        topic, writer_profile);
    while (writer.matched() == 0 && !services::StopRequested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    planner::PlannedKnot knot;
    knot.C.assign(4, {0.1, 2.0, 0.1});  // A 4-section knot, about 1 KB.
    for (int k = 0; k < 6; ++k) {
      knot.contacts.push_back(
          {k % 4, 0.05, {0.1, 0.2, 0.3}, {0, 0, 1}, {0.1, 0.2, 0.31}, 0.002});
    }
    msg::KnotConfiguration m = services::ToMsg(knot, 1, {});
    for (int i = 0; i < count && !services::StopRequested(); ++i) {
      m.index(i);
      m.header().stamp(services::ToTimeMsg(SteadyNs()));
      writer.Write(m);
      std::this_thread::sleep_for(std::chrono::microseconds(period_us));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    return 0;
  }
  auto reader =
      node.MakeReader<msg::KnotConfigurationPubSubType>(topic, reader_profile);
  std::vector<double> us;
  msg::KnotConfiguration m;
  while (static_cast<int>(us.size()) < count && !services::StopRequested()) {
    if (!reader.Take(&m, 1.0)) continue;
    us.push_back(
        1e-3 * double(SteadyNs() - services::FromTimeMsg(m.header().stamp())));
  }
  if (us.empty()) return 1;
  std::sort(us.begin(), us.end());
  auto q = [&](double f) {
    return us[std::min(us.size() - 1, size_t(f * us.size()))];
  };
  std::printf(
      "knot latency over %zu samples: p50 %.1f us, p90 %.1f us, p99 %.1f us\n",
      us.size(), q(0.5), q(0.9), q(0.99));
  return 0;
}
