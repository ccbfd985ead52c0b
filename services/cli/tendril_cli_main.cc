// tendril-cli: look at and poke a running Tendril system over DDS, like
// `ros2 topic list/echo`.
//
//   tendril-cli topics [--seconds S]        participants' topics and types
//   tendril-cli echo TOPIC [--count N]      samples as JSON lines
//   tendril-cli request SCENE [--strategy S] [--seed N] [--plan-id N]
//                             [--wait] [--timeout S]
//   tendril-cli control hold|resume|abort [--timeout S]
//   tendril-cli record --out FILE.mcap [TOPIC ...]
//   tendril-cli play FILE.mcap [--rate R] [--wait-for-subscribers N]
//   tendril-cli replay FILE.mcap --out RESULT.json [--world W] [--plugin P]
//   tendril-cli mcap info FILE | mcap recover FILE [--out F]
//
// Common options: --local (keep traffic on this machine), --domain N.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cli_commands.h"
#include "octomap_msgs/msg/OctomapPubSubTypes.h"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/msg/ExecutorPubSubTypes.h"
#include "tendril/msg/MeshBlocksPubSubTypes.h"
#include "tendril/msg/PartialMeshPubSubTypes.h"
#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/msg/SimPubSubTypes.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/codec.h"
#include "tendril/services/log.h"
#include "tendril/services/node.h"

namespace {

using namespace tendril;
using nlohmann::json;
namespace topics = services::topics;

constexpr const char* kUsage = R"(usage: tendril-cli COMMAND [options]

commands:
  topics [--seconds S]       list topics and types seen through discovery
  echo TOPIC [--count N]     print samples of a Tendril topic as JSON lines
  request SCENE [--strategy S] [--seed N] [--plan-id N] [--wait]
          [--timeout S] [--readers N]
                             ask the planner for a grasp (once N readers,
                             default 1, match: e.g. 2 with a recorder);
                             with --wait, exit 0 on force closure, 1
                             without, 2 on failure
  control hold|resume|abort [--timeout S]
                             command the executor (waits S s, default
                             30, for it to match)
  record --out FILE.mcap [TOPIC...] [--duration S]
                             record rt/tendril/ topics to MCAP until
                             SIGINT/SIGTERM
  play FILE.mcap [--topics T]... [--rate R] [--wait-for-subscribers N]
                             republish a recording with its recorded QoS
  replay FILE.mcap --out RESULT.json [--world WORLD.obj]
         [--plugin fusion|model] [--scene SCENE]
                             plan again, in one process and in lockstep, on
                             a recorded grasp's camera frames and arm state
  mcap info FILE             topics, types, counts, duration and rates
  mcap recover FILE [--out F]
                             rebuild a valid file from every complete chunk

options: --local (traffic stays on this machine), --domain N,
  --profile NAME, --security DIR (deploy/pki.sh files), --identity NAME
)";

json Header(const std_msgs::msg::Header& h) {
  return {
      {"stamp", {{"sec", h.stamp().sec()}, {"nanosec", h.stamp().nanosec()}}},
      {"frame_id", h.frame_id()}};
}
json Config(const msg::ArmConfiguration& c) {
  json out = json::array();
  for (const auto& s : c.sections()) {
    out.push_back({{"length", s.length()},
                   {"curvature", s.curvature()},
                   {"phi", s.phi()}});
  }
  return out;
}
json Vec(const msg::Vector3& v) { return json::array({v.x(), v.y(), v.z()}); }
json Metrics(const msg::PlanMetrics& m) {
  return {{"knots", m.knots()},
          {"planning_time_per_knot_ms", m.planning_time_per_knot_ms()},
          {"total_planning_time_s", m.total_planning_time_s()},
          {"avg_collision_checks_per_knot", m.avg_collision_checks_per_knot()},
          {"path_length_m", m.path_length_m()},
          {"epsilon", m.epsilon()}};
}

json ToJson(const msg::ArmState& m) {
  return {{"header", Header(m.header())},
          {"measured", Config(m.measured())},
          {"insertion", m.insertion()}};
}
json ToJson(const msg::ArmContacts& m) {
  json contacts = json::array(), collisions = json::array();
  for (const auto& c : m.contacts()) {
    contacts.push_back(
        {{"section", c.section()},
         {"point", {c.point().x(), c.point().y(), c.point().z()}},
         {"gap", c.gap()}});
  }
  for (const auto& c : m.collisions()) {
    collisions.push_back({{"section", c.section()}, {"other", c.other()}});
  }
  return {{"header", Header(m.header())},
          {"arm_in", m.arm_in()},
          {"contacts", contacts},
          {"collisions", collisions}};
}
json ToJson(const msg::ArmCommand& m) {
  return {{"header", Header(m.header())},
          {"sequence_number", m.sequence_number()},
          {"setpoint", Config(m.setpoint())}};
}
json ToJson(const msg::KnotConfiguration& m) {
  json contacts = json::array();
  for (const auto& c : m.contacts()) {
    contacts.push_back({{"section", c.section()},
                        {"point", Vec(c.point())},
                        {"normal", Vec(c.normal())},
                        {"gap", c.gap()}});
  }
  return {{"header", Header(m.header())},
          {"plan_id", m.plan_id()},
          {"index", m.index()},
          {"configuration", Config(m.configuration())},
          {"moved_section", m.moved_section()},
          {"contacts", contacts},
          {"metrics", Metrics(m.metrics())},
          {"view",
           {{"updated", m.view().updated()},
            {"frame_stamp",
             {{"sec", m.view().frame_stamp().sec()},
              {"nanosec", m.view().frame_stamp().nanosec()}}},
            {"frames", m.view().frames()},
            {"map_updated", m.view().map_updated()},
            {"map_stamp",
             {{"sec", m.view().map_stamp().sec()},
              {"nanosec", m.view().map_stamp().nanosec()}}}}}};
}
const char* PlannerStateName(msg::PlannerState s) {
  switch (s) {
    case msg::PLANNER_IDLE:
      return "idle";
    case msg::PLANNER_PROBING:
      return "probing";
    case msg::PLANNER_PAUSED:
      return "paused";
    case msg::PLANNER_FORCE_CLOSURE:
      return "force_closure";
    case msg::PLANNER_NO_FORCE_CLOSURE:
      return "no_force_closure";
    case msg::PLANNER_FAILED:
      return "failed";
  }
  return "unknown";
}
json ToJson(const msg::PlannerStatus& m) {
  return {{"header", Header(m.header())},
          {"plan_id", m.plan_id()},
          {"state", PlannerStateName(m.state())},
          {"message", m.message()},
          {"metrics", Metrics(m.metrics())}};
}
json ToJson(const msg::ExecutorStatus& m) {
  static const char* names[] = {"idle", "moving", "holding", "stale_state",
                                "aborted"};
  return {{"header", Header(m.header())},
          {"plan_id", m.plan_id()},
          {"state", names[std::min<int>(m.state(), 4)]},
          {"knot_index", m.knot_index()},
          {"rejected_knots", m.rejected_knots()},
          {"message", m.message()}};
}
json ToJson(const msg::GraspRequest& m) {
  return {{"header", Header(m.header())}, {"plan_id", m.plan_id()},
          {"scene", m.scene()},           {"target_id", m.target_id()},
          {"strategy", m.strategy()},     {"seed", m.seed()}};
}
json ToJson(const msg::PartialMesh& m) {
  return {{"header", Header(m.header())},
          {"version", m.version()},
          {"is_delta", m.is_delta()},
          {"base_version", m.base_version()},
          {"first_vertex", m.first_vertex()},
          {"vertices", m.vertices().size()},
          {"first_triangle", m.first_triangle()},
          {"triangles", m.triangles().size()},
          {"updates", m.updates().size()},
          {"frames", m.frames()}};
}
// Blocks print their ids and sizes, not their vertices.
json ToJson(const msg::MeshBlocks& m) {
  std::size_t vertices = 0, triangles = 0;
  json ids = json::array();
  for (const msg::MeshBlock& b : m.blocks()) {
    vertices += b.edge_ids().size();
    triangles += b.triangles().size() / 3;
    ids.push_back(b.block_id());
  }
  return {{"header", Header(m.header())},
          {"sequence_number", m.sequence_number()},
          {"is_snapshot", m.is_snapshot()},
          {"snapshot_id", m.snapshot_id()},
          {"part", m.part()},
          {"parts", m.parts()},
          {"num_blocks", m.num_blocks()},
          {"block_ids", ids},
          {"vertices", vertices},
          {"triangles", triangles},
          {"frames", m.frames()}};
}
json ToJson(const octomap_msgs::msg::Octomap& m) {
  return {{"header", Header(m.header())},
          {"binary", m.binary()},
          {"id", m.id()},
          {"resolution", m.resolution()},
          {"data_bytes", m.data().size()}};
}

// Images print their layout, not their pixels.
json ToJson(const sensor_msgs::msg::Image& m) {
  return {{"header", Header(m.header())},
          {"height", m.height()},
          {"width", m.width()},
          {"encoding", m.encoding()},
          {"step", m.step()},
          {"data_bytes", m.data().size()}};
}
json ToJson(const sensor_msgs::msg::CameraInfo& m) {
  return {{"header", Header(m.header())},
          {"height", m.height()},
          {"width", m.width()},
          {"distortion_model", m.distortion_model()},
          {"k", m.k()}};
}

template <class PubSubType>
int Echo(services::Node& node, const services::TopicSpec& topic, long count) {
  auto reader = node.MakeReader<PubSubType>(topic);
  typename PubSubType::type sample;
  long printed = 0;
  while (!services::StopRequested() && (count <= 0 || printed < count)) {
    if (!reader.Take(&sample, 0.2)) continue;
    std::printf("%s\n", ToJson(sample).dump().c_str());
    std::fflush(stdout);
    ++printed;
  }
  return 0;
}

class DiscoveryListener
    : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_publisher_discovery(
      eprosima::fastdds::dds::DomainParticipant*,
      eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    seen_.insert(
        {info.info.topicName().to_string(), info.info.typeName().to_string()});
  }
  void on_subscriber_discovery(
      eprosima::fastdds::dds::DomainParticipant*,
      eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    seen_.insert(
        {info.info.topicName().to_string(), info.info.typeName().to_string()});
  }
  std::set<std::pair<std::string, std::string>> seen() {
    std::lock_guard<std::mutex> lock(mutex_);
    return seen_;
  }

 private:
  std::mutex mutex_;
  std::set<std::pair<std::string, std::string>> seen_;
};

int Fail(const std::string& what) {
  services::Log(what);
  return 2;
}

// Every command takes the common options.
services::ArgParser CommandParser(const std::string& command,
                                  services::NodeArgs* node_args) {
  services::ArgParser args("tendril-cli " + command, kUsage);
  node_args->AddTo(&args);
  return args;
}

int Topics(int argc, char** argv) {
  services::NodeArgs node_args;
  double seconds = 2.0;
  services::ArgParser args = CommandParser("topics", &node_args);
  args.Number("--seconds", &seconds, 0.0, 3600.0);
  if (auto code = args.ParseOrExitCode(argc, argv, 2)) return *code;
  DiscoveryListener listener;
  services::NodeOptions node_options = node_args.options();
  node_options.listener = &listener;
  services::Node node("tendril-cli", node_options);
  const double until = services::MonotonicSeconds() + seconds;
  while (!services::StopRequested() && services::MonotonicSeconds() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (const auto& [topic, type] : listener.seen()) {
    std::printf("%s  [%s]\n", topic.c_str(), type.c_str());
  }
  return 0;
}

int EchoCommand(int argc, char** argv) {
  services::NodeArgs node_args;
  long count = 0;
  std::vector<std::string> positionals;
  services::ArgParser args = CommandParser("echo", &node_args);
  args.Integer("--count", &count, 0, 1L << 40);
  args.Positionals(&positionals);
  if (auto code = args.ParseOrExitCode(argc, argv, 2)) return *code;
  if (positionals.size() != 1) return Fail("echo needs one TOPIC");
  const services::TopicSpec* t = topics::Find(positionals[0]);
  if (t == nullptr) return Fail("echo does not know topic " + positionals[0]);
  services::Node node("tendril-cli", node_args.options());
  const std::string name = t->name;
  if (name == topics::kArmState.name)
    return Echo<msg::ArmStatePubSubType>(node, *t, count);
  if (name == topics::kArmCommand.name)
    return Echo<msg::ArmCommandPubSubType>(node, *t, count);
  if (name == topics::kKnots.name)
    return Echo<msg::KnotConfigurationPubSubType>(node, *t, count);
  if (name == topics::kPlannerStatus.name)
    return Echo<msg::PlannerStatusPubSubType>(node, *t, count);
  if (name == topics::kExecutorStatus.name)
    return Echo<msg::ExecutorStatusPubSubType>(node, *t, count);
  if (name == topics::kSimContacts.name)
    return Echo<msg::ArmContactsPubSubType>(node, *t, count);
  if (name == topics::kGraspRequest.name)
    return Echo<msg::GraspRequestPubSubType>(node, *t, count);
  if (name == topics::kTipColor.name || name == topics::kTipDepth.name)
    return Echo<sensor_msgs::msg::ImagePubSubType>(node, *t, count);
  if (name == topics::kTipCameraInfo.name)
    return Echo<sensor_msgs::msg::CameraInfoPubSubType>(node, *t, count);
  if (name == topics::kPartialMesh.name)
    return Echo<msg::PartialMeshPubSubType>(node, *t, count);
  if (name == topics::kMeshBlocks.name)
    return Echo<msg::MeshBlocksPubSubType>(node, *t, count);
  if (name == topics::kOctomap.name)
    return Echo<octomap_msgs::msg::OctomapPubSubType>(node, *t, count);
  return Fail("echo cannot print topic " + name);
}

int Request(int argc, char** argv) {
  services::NodeArgs node_args;
  std::string strategy;
  long seed = 0, plan_id = 1, readers = 1;
  double timeout = 60.0;
  bool wait = false;
  std::vector<std::string> positionals;
  services::ArgParser args = CommandParser("request", &node_args);
  args.Choice("--strategy", &strategy, {"nearest", "farthest", "random"});
  args.Integer("--seed", &seed, 0, std::numeric_limits<long>::max());
  args.Integer("--plan-id", &plan_id, 1, std::numeric_limits<long>::max());
  args.Number("--timeout", &timeout, 0.0, 86400.0);
  args.Flag("--wait", &wait);
  args.Integer("--readers", &readers, 1, 1000);
  args.Positionals(&positionals);
  if (auto code = args.ParseOrExitCode(argc, argv, 2)) return *code;
  if (positionals.size() != 1) return Fail("request needs one SCENE");
  services::Node node("tendril-cli", node_args.options());
  auto writer =
      node.MakeWriter<msg::GraspRequestPubSubType>(topics::kGraspRequest);
  auto status =
      node.MakeReader<msg::PlannerStatusPubSubType>(topics::kPlannerStatus);
  const double deadline = services::MonotonicSeconds() + timeout;
  // The planner, and with --readers N also a recorder and other listeners.
  while (writer.matched() < readers &&
         services::MonotonicSeconds() < deadline &&
         !services::StopRequested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (writer.matched() == 0) return Fail("no planner answered in time");
  if (writer.matched() < readers) {
    return Fail("only " + std::to_string(writer.matched()) + " of " +
                std::to_string(readers) + " request readers matched in time");
  }
  msg::GraspRequest req;
  req.header().stamp(services::ToTimeMsg(services::NowNanoseconds()));
  req.plan_id(static_cast<std::uint64_t>(plan_id));
  req.scene(positionals[0]);
  req.strategy(strategy);
  req.seed(static_cast<std::uint64_t>(seed));
  writer.Write(req);
  if (!writer.WaitForAcknowledgments(5.0)) {
    return Fail("the planner did not acknowledge the request");
  }
  if (!wait) return 0;
  msg::PlannerStatus st;
  while (!services::StopRequested() &&
         services::MonotonicSeconds() < deadline) {
    if (!status.Take(&st, 0.2) || st.plan_id() != req.plan_id()) continue;
    if (st.state() == msg::PLANNER_FORCE_CLOSURE ||
        st.state() == msg::PLANNER_NO_FORCE_CLOSURE ||
        st.state() == msg::PLANNER_FAILED) {
      std::printf("%s\n", ToJson(st).dump().c_str());
      return st.state() == msg::PLANNER_FORCE_CLOSURE      ? 0
             : st.state() == msg::PLANNER_NO_FORCE_CLOSURE ? 1
                                                           : 2;
    }
  }
  return Fail("no final planner status in time");
}

int Control(int argc, char** argv) {
  services::NodeArgs node_args;
  // Discovery of a busy machine's executor can take seconds.
  double timeout = 30.0;
  std::vector<std::string> positionals;
  services::ArgParser args = CommandParser("control", &node_args);
  args.Number("--timeout", &timeout, 0.0, 86400.0);
  args.Positionals(&positionals);
  if (auto code = args.ParseOrExitCode(argc, argv, 2)) return *code;
  msg::ExecutorControl ctl;
  const std::string what = positionals.size() == 1 ? positionals[0] : "";
  if (what == "hold") {
    ctl.command(msg::EXECUTOR_HOLD);
  } else if (what == "resume") {
    ctl.command(msg::EXECUTOR_RESUME);
  } else if (what == "abort") {
    ctl.command(msg::EXECUTOR_ABORT);
  } else {
    return Fail("control takes one of hold, resume or abort");
  }
  services::Node node("tendril-cli", node_args.options());
  auto writer =
      node.MakeWriter<msg::ExecutorControlPubSubType>(topics::kExecutorControl);
  const double deadline = services::MonotonicSeconds() + timeout;
  while (writer.matched() == 0 && services::MonotonicSeconds() < deadline &&
         !services::StopRequested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (writer.matched() == 0) return Fail("no executor answered in time");
  writer.Write(ctl);
  if (!writer.WaitForAcknowledgments(5.0)) {
    return Fail("the executor did not acknowledge the command");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  services::SetLogProgram("tendril-cli");
  const std::string command = argc >= 2 ? argv[1] : "";
  if (command == "-h" || command == "--help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  services::InstallStopSignals();
  try {
    if (command == "topics") return Topics(argc, argv);
    if (command == "echo") return EchoCommand(argc, argv);
    if (command == "request") return Request(argc, argv);
    if (command == "control") return Control(argc, argv);
    if (command == "record") return cli::RecordCommand(argc, argv);
    if (command == "play") return cli::PlayCommand(argc, argv);
    if (command == "replay") return cli::ReplayCommand(argc, argv);
    if (command == "mcap") {
      const std::string sub = argc >= 3 ? argv[2] : "";
      if (sub == "info") return cli::McapInfoCommand(argc, argv);
      if (sub == "recover") return cli::McapRecoverCommand(argc, argv);
      return Fail("mcap takes info or recover (see --help)");
    }
  } catch (const std::exception& e) {
    return Fail(e.what());
  }
  std::fputs(kUsage, stderr);
  return Fail(command.empty() ? "give a command"
                              : "unknown command " + command + " (see --help)");
}
