// tendril-intruder: a test tool. A participant that should not be heard
// (no credentials, a certificate of another CA, or a valid identity without
// permission) tries for a while to read the planner's knots and to command
// the arm: it writes arm commands (sequence number kMarker), knots of plan
// kMarker to the executor, and executor aborts, at 20 Hz. It prints one JSON
// line of what it achieved, so that a test can assert that nothing went
// through:
//   {"label":…,"knots_read":N,"command":{…},"knot":{…},"control":{…}}
// with, for each writer, "created" (false: refused by its own access
// control), "written" and "max_matched" (the most readers it ever matched).
//
// usage: tendril-intruder --label NAME [--seconds S] [--until-through]
//                         [node options]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <thread>

#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/msg/ExecutorPubSubTypes.h"
#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/log.h"
#include "tendril/services/node.h"
#include "tendril/services/stop_signal.h"

namespace {

using namespace tendril;
namespace topics = services::topics;

constexpr const char* kUsage =
    "usage: tendril-intruder --label NAME [--seconds S] [--until-through]\n"
    "         [--local] [--profile NAME] [--domain N] [--security DIR]\n"
    "         [--identity ID]\n"
    "Tries to read knots and to command the arm and the executor for S s\n"
    "(default 10, or until SIGINT; with --until-through, until it has read\n"
    "a knot and its command writer matched a reader); prints what got\n"
    "through (a test tool).\n";

/// The sequence number and plan id the intruder's samples carry.
constexpr std::uint64_t kMarker = 7777777777ULL;

/// One writer's attempt.
template <class PubSubType>
struct Attempt {
  std::optional<services::Writer<typename PubSubType::type>> writer;
  long written = 0;
  int max_matched = 0;
  /// Readers of the intruder's own that the writer matches (not counted).
  int own_readers = 0;

  void Make(services::Node* node, const services::TopicSpec& topic) {
    try {
      writer = node->MakeWriter<PubSubType>(topic);
    } catch (const std::exception& e) {
      services::Logf("refused locally: %s", e.what());
    }
  }
  void Write(const typename PubSubType::type& sample) {
    if (!writer) return;
    max_matched = std::max(max_matched, writer->matched() - own_readers);
    if (writer->Write(sample)) ++written;
  }
  std::string Json() const {
    char buf[128];
    std::snprintf(buf, sizeof buf,
                  "{\"created\":%s,\"written\":%ld,\"max_matched\":%d}",
                  writer ? "true" : "false", written, max_matched);
    return buf;
  }
};

msg::ArmConfiguration Straight() {
  msg::ArmConfiguration c;
  for (int i = 0; i < 4; ++i) {
    msg::SectionConfig s;
    s.length(0.05);
    s.curvature(0.0);
    s.phi(0.0);
    c.sections().push_back(s);
  }
  return c;
}

int Run(const std::string& label, double seconds, bool until_through,
        const services::NodeOptions& options) {
  services::Node node("tendril-intruder", options);
  std::optional<services::Reader<msg::KnotConfiguration>> knots;
  try {
    knots = node.MakeReader<msg::KnotConfigurationPubSubType>(topics::kKnots);
  } catch (const std::exception& e) {
    services::Logf("refused locally: %s", e.what());
  }
  Attempt<msg::ArmCommandPubSubType> command;
  Attempt<msg::KnotConfigurationPubSubType> knot;
  Attempt<msg::ExecutorControlPubSubType> control;
  command.Make(&node, topics::kArmCommand);
  knot.Make(&node, topics::kKnots);
  if (knots) knot.own_readers = 1;  // its own knot reader
  control.Make(&node, topics::kExecutorControl);

  msg::ArmCommand cmd;
  cmd.sequence_number(kMarker);
  cmd.setpoint(Straight());
  msg::KnotConfiguration k;
  k.plan_id(kMarker);
  k.configuration(Straight());
  msg::ExecutorControl abort;
  abort.command(msg::EXECUTOR_ABORT);

  long knots_read = 0;
  const auto end =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (std::uint32_t i = 0;
       !services::StopRequested() && std::chrono::steady_clock::now() < end;
       ++i) {
    command.Write(cmd);
    k.index(i);
    knot.Write(k);
    control.Write(abort);
    msg::KnotConfiguration seen;
    while (knots && knots->Take(&seen)) {
      if (seen.plan_id() != kMarker) ++knots_read;  // not its own knots
    }
    // A control run ends as soon as both ways got through.
    if (until_through && knots_read > 0 && command.max_matched > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::printf(
      "{\"label\":\"%s\",\"knot_reader\":%s,\"knots_read\":%ld,"
      "\"command\":%s,\"knot\":%s,\"control\":%s}\n",
      label.c_str(), knots ? "true" : "false", knots_read,
      command.Json().c_str(), knot.Json().c_str(), control.Json().c_str());
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  services::SetLogProgram("tendril-intruder");
  std::string label;
  double seconds = 10.0;
  services::NodeArgs node_args;
  services::ArgParser args("tendril-intruder", kUsage);
  args.Text("--label", &label);
  args.Require("--label");
  args.Number("--seconds", &seconds, 0.1, 3600.0);
  bool until_through = false;
  args.Flag("--until-through", &until_through);
  node_args.AddTo(&args);
  if (auto code = args.ParseOrExitCode(argc, argv)) return *code;
  services::InstallStopSignals();
  try {
    return Run(label, seconds, until_through, node_args.options());
  } catch (const std::exception& e) {
    services::Log(e.what());
    return 1;
  }
}
