// tendril-cli: look at and poke a running Tendril system over DDS, like
// `ros2 topic list/echo`.
//
//   tendril-cli topics [--seconds S]        participants' topics and types
//   tendril-cli echo TOPIC [--count N]      samples as JSON lines
//   tendril-cli request SCENE [--strategy S] [--seed N] [--plan-id N]
//                             [--wait] [--timeout S]
//   tendril-cli control hold|resume|abort [--timeout S]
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

#include "raw_sample_type.h"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/msg/ExecutorPubSubTypes.h"
#include "tendril/msg/PartialMeshPubSubTypes.h"
#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/msg/SimPubSubTypes.h"
#include "tendril/services/codec.h"
#include "tendril/services/node.h"
#include "tendril/services/topics.h"

namespace {

using namespace tendril;
using nlohmann::json;
namespace topics = services::topics;

constexpr const char* kUsage = R"(usage: tendril-cli COMMAND [options]

commands:
  topics [--seconds S]       list topics and types seen through discovery
  echo TOPIC [--count N]     print samples of a Tendril topic as JSON lines
  request SCENE [--strategy S] [--seed N] [--plan-id N] [--wait]
          [--timeout S]      ask the planner for a grasp; with --wait, exit 0
                             on force closure, 1 without, 2 on failure
  control hold|resume|abort [--timeout S]
                             command the executor (waits S s, default
                             30, for it to match)
  inject-garbage             publish one malformed sample on every input
                             topic (tests: each service must log and drop it)

options: --local (traffic stays on this machine), --domain N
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
// Discovery before injecting: every writer matched by some reader (up to
// 10 s), then a little more so that every reader of a topic has matched too.
template <class... Writers>
void WaitForReaders(const Writers&... writers) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline &&
         ((writers.matched() == 0) || ...)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
}

// Publishes, from a participant of its own, payloads that do not decode on
// every input topic under the topic's real type name.
int InjectUndecodable(const services::NodeOptions& node_options) {
  using services::RawSampleType;
  services::Node raw("tendril-cli-raw", node_options);
  auto state_w = raw.MakeWriter<RawSampleType<msg::ArmStatePubSubType>>(
      topics::kArmState, "sensor_writer");
  auto cmd_w = raw.MakeWriter<RawSampleType<msg::ArmCommandPubSubType>>(
      topics::kArmCommand, "command_writer");
  auto knot_w = raw.MakeWriter<RawSampleType<msg::KnotConfigurationPubSubType>>(
      topics::kKnots, "knot_writer");
  auto req_w = raw.MakeWriter<RawSampleType<msg::GraspRequestPubSubType>>(
      topics::kGraspRequest, "request_writer");
  auto mesh_w = raw.MakeWriter<RawSampleType<msg::PartialMeshPubSubType>>(
      topics::kPartialMesh, "latched_writer");
  auto depth_w =
      raw.MakeWriter<RawSampleType<sensor_msgs::msg::ImagePubSubType>>(
          topics::kTipDepth, "sensor_writer");
  auto info_w =
      raw.MakeWriter<RawSampleType<sensor_msgs::msg::CameraInfoPubSubType>>(
          topics::kTipCameraInfo, "sensor_writer");
  auto control_w =
      raw.MakeWriter<RawSampleType<msg::ExecutorControlPubSubType>>(
          topics::kExecutorControl, "request_writer");
  WaitForReaders(state_w, cmd_w, knot_w, req_w, depth_w, info_w);
  for (const auto& payload : services::UndecodablePayloads()) {
    for (int k = 0; k < 3; ++k) {
      state_w.Write(payload);
      cmd_w.Write(payload);
      knot_w.Write(payload);
      req_w.Write(payload);
      mesh_w.Write(payload);
      depth_w.Write(payload);
      info_w.Write(payload);
      control_w.Write(payload);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  knot_w.WaitForAcknowledgments(5.0);
  req_w.WaitForAcknowledgments(5.0);
  mesh_w.WaitForAcknowledgments(5.0);
  control_w.WaitForAcknowledgments(5.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return 0;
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
          {"metrics", Metrics(m.metrics())}};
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
          {"updates", m.updates().size()}};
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
int Echo(services::Node& node, const std::string& topic,
         const std::string& profile, long count) {
  auto reader = node.MakeReader<PubSubType>(topic, profile);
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
  std::fprintf(stderr, "tendril-cli: %s\n", what.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string command = argv[1];
  if (command == "-h" || command == "--help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  services::NodeOptions node_options;
  std::vector<std::string> args;
  std::map<std::string, std::string> opts;
  bool wait = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--local") {
      node_options.participant_profile = "tendril_participant_local";
    } else if (a == "--wait") {
      wait = true;
    } else if (a.rfind("--", 0) == 0) {
      if (i + 1 >= argc) return Fail(a + " needs a value");
      opts[a] = argv[++i];
    } else {
      args.push_back(a);
    }
  }
  if (opts.count("--domain"))
    node_options.domain_id = std::atoi(opts["--domain"].c_str());
  services::InstallStopSignals();
  try {
    if (command == "topics") {
      DiscoveryListener listener;
      node_options.listener = &listener;
      services::Node node("tendril-cli", node_options);
      const double seconds =
          opts.count("--seconds") ? std::atof(opts["--seconds"].c_str()) : 2.0;
      const double until = services::MonotonicSeconds() + seconds;
      while (!services::StopRequested() &&
             services::MonotonicSeconds() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      for (const auto& [topic, type] : listener.seen()) {
        std::printf("%s  [%s]\n", topic.c_str(), type.c_str());
      }
      return 0;
    }
    if (command == "echo") {
      if (args.size() != 1) return Fail("echo needs one TOPIC");
      const long count =
          opts.count("--count") ? std::atol(opts["--count"].c_str()) : 0;
      services::Node node("tendril-cli", node_options);
      const std::string& t = args[0];
      if (t == topics::kArmState)
        return Echo<msg::ArmStatePubSubType>(node, t, "sensor_reader", count);
      if (t == topics::kArmCommand)
        return Echo<msg::ArmCommandPubSubType>(node, t, "command_reader",
                                               count);
      if (t == topics::kKnots)
        return Echo<msg::KnotConfigurationPubSubType>(node, t, "knot_reader",
                                                      count);
      if (t == topics::kPlannerStatus)
        return Echo<msg::PlannerStatusPubSubType>(node, t, "latched_reader",
                                                  count);
      if (t == topics::kExecutorStatus)
        return Echo<msg::ExecutorStatusPubSubType>(node, t, "latched_reader",
                                                   count);
      if (t == topics::kSimContacts)
        return Echo<msg::ArmContactsPubSubType>(node, t, "sensor_reader",
                                                count);
      if (t == topics::kGraspRequest)
        return Echo<msg::GraspRequestPubSubType>(node, t, "request_reader",
                                                 count);
      if (t == topics::kTipColor || t == topics::kTipDepth)
        return Echo<sensor_msgs::msg::ImagePubSubType>(node, t, "sensor_reader",
                                                       count);
      if (t == topics::kTipCameraInfo)
        return Echo<sensor_msgs::msg::CameraInfoPubSubType>(
            node, t, "sensor_reader", count);
      if (t == topics::kPartialMesh)
        return Echo<msg::PartialMeshPubSubType>(node, t, "latched_reader",
                                                count);
      return Fail("echo does not know topic " + t);
    }
    if (command == "request") {
      if (args.size() != 1) return Fail("request needs one SCENE");
      services::Node node("tendril-cli", node_options);
      auto writer = node.MakeWriter<msg::GraspRequestPubSubType>(
          topics::kGraspRequest, "request_writer");
      auto status = node.MakeReader<msg::PlannerStatusPubSubType>(
          topics::kPlannerStatus, "latched_reader");
      const double timeout =
          opts.count("--timeout") ? std::atof(opts["--timeout"].c_str()) : 60.0;
      const double deadline = services::MonotonicSeconds() + timeout;
      while (writer.matched() == 0 && services::MonotonicSeconds() < deadline &&
             !services::StopRequested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (writer.matched() == 0) return Fail("no planner answered in time");
      msg::GraspRequest req;
      req.header().stamp(services::ToTimeMsg(services::NowNanoseconds()));
      req.plan_id(opts.count("--plan-id")
                      ? std::strtoull(opts["--plan-id"].c_str(), nullptr, 10)
                      : 1);
      req.scene(args[0]);
      if (opts.count("--strategy")) req.strategy(opts["--strategy"]);
      if (opts.count("--seed"))
        req.seed(std::strtoull(opts["--seed"].c_str(), nullptr, 10));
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
    if (command == "inject-garbage") {
      services::Node node("tendril-cli", node_options);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      auto state_w = node.MakeWriter<msg::ArmStatePubSubType>(topics::kArmState,
                                                              "sensor_writer");
      auto cmd_w = node.MakeWriter<msg::ArmCommandPubSubType>(
          topics::kArmCommand, "command_writer");
      auto knot_w = node.MakeWriter<msg::KnotConfigurationPubSubType>(
          topics::kKnots, "knot_writer");
      auto req_w = node.MakeWriter<msg::GraspRequestPubSubType>(
          topics::kGraspRequest, "request_writer");
      auto mesh_w = node.MakeWriter<msg::PartialMeshPubSubType>(
          topics::kPartialMesh, "latched_writer");
      auto depth_w = node.MakeWriter<sensor_msgs::msg::ImagePubSubType>(
          topics::kTipDepth, "sensor_writer");
      auto info_w = node.MakeWriter<sensor_msgs::msg::CameraInfoPubSubType>(
          topics::kTipCameraInfo, "sensor_writer");
      WaitForReaders(state_w, cmd_w, knot_w, req_w, depth_w, info_w);
      // Best-effort topics carry each bad sample a few times, apart, so a
      // keep-last reader that the live publisher refills still takes one.
      auto repeat = [](auto&& write) {
        for (int k = 0; k < 5; ++k) {
          write();
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      };
      msg::SectionConfig bad;
      bad.length(nan);
      bad.curvature(-5.0);
      msg::ArmState st;
      st.measured().sections().push_back(bad);  // Wrong count, NaN.
      repeat([&] { state_w.Write(st); });
      msg::ArmCommand cmd;
      cmd.sequence_number(~0ull);
      cmd.setpoint().sections().assign(9, bad);
      repeat([&] { cmd_w.Write(cmd); });
      msg::KnotConfiguration knot;
      knot.index(3);
      knot.moved_section(77);
      knot.configuration().sections().assign(4, bad);
      knot_w.Write(knot);
      msg::GraspRequest req;
      req.plan_id(999);
      req.scene("/nonexistent/scene.yaml");
      req_w.Write(req);
      msg::PartialMesh mesh;
      mesh.is_delta(true);
      mesh.base_version(12345);
      msg::MeshTriangle t;
      t.a(1000000);
      mesh.triangles().push_back(t);
      mesh_w.Write(mesh);
      sensor_msgs::msg::Image img;
      img.width(100);
      img.height(100);
      img.encoding("32FC1");
      img.step(400);
      img.data().resize(17);  // Far too short.
      repeat([&] { depth_w.Write(img); });
      sensor_msgs::msg::CameraInfo ci;  // No focal length.
      repeat([&] { info_w.Write(ci); });
      knot_w.WaitForAcknowledgments(5.0);
      req_w.WaitForAcknowledgments(5.0);
      mesh_w.WaitForAcknowledgments(5.0);
      return InjectUndecodable(node_options);
    }
    if (command == "control") {
      if (args.size() != 1) return Fail("control needs hold, resume or abort");
      msg::ExecutorControl ctl;
      if (args[0] == "hold")
        ctl.command(msg::EXECUTOR_HOLD);
      else if (args[0] == "resume")
        ctl.command(msg::EXECUTOR_RESUME);
      else if (args[0] == "abort")
        ctl.command(msg::EXECUTOR_ABORT);
      else
        return Fail("control takes hold, resume or abort");
      services::Node node("tendril-cli", node_options);
      auto writer = node.MakeWriter<msg::ExecutorControlPubSubType>(
          topics::kExecutorControl, "request_writer");
      // Discovery of a busy machine's executor can take seconds.
      const double timeout =
          opts.count("--timeout") ? std::atof(opts["--timeout"].c_str()) : 30.0;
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
  } catch (const std::exception& e) {
    return Fail(e.what());
  }
  return Fail("unknown command " + command + " (see --help)");
}
