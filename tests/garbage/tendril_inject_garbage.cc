// tendril-inject-garbage: a test tool. Publishes malformed and
// out-of-range samples on every input topic of Tendril's services, and then
// payloads that do not decode at all under the real type names, so a test
// can check that every service logs and drops them and goes on.
//
// usage: tendril-inject-garbage [--local] [--domain N]

#include <chrono>
#include <cstdio>
#include <exception>
#include <limits>
#include <thread>

#include "raw_sample_type.h"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/msg/ExecutorPubSubTypes.h"
#include "tendril/msg/PartialMeshPubSubTypes.h"
#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/log.h"
#include "tendril/services/node.h"

namespace {

using namespace tendril;
namespace topics = services::topics;

constexpr const char* kUsage =
    "usage: tendril-inject-garbage [--local] [--domain N]\n"
    "Publishes malformed samples on every input topic (a test tool).\n";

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

// Best-effort topics carry each bad sample densely for a while: a keep-last
// reader that a live publisher refills (the executor streams commands at
// 500 Hz) keeps a sample only until the next one, so a reader that a loaded
// machine lets take only now and then must find garbage there when it
// does. Five writes 20 ms apart were missed by the simulator in 1 of 5
// runs under load; 100 writes 2 ms apart span 0.2 s.
template <class Write>
void RepeatOnBestEffort(Write&& write) {
  for (int k = 0; k < 100; ++k) {
    write();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// Publishes, from a participant of its own, payloads that do not decode on
// every input topic under the topic's real type name.
int InjectUndecodable(const services::NodeOptions& node_options) {
  using services::RawSampleType;
  services::Node raw("tendril-inject-garbage-raw", node_options);
  auto state_w =
      raw.MakeWriter<RawSampleType<msg::ArmStatePubSubType>>(topics::kArmState);
  auto cmd_w = raw.MakeWriter<RawSampleType<msg::ArmCommandPubSubType>>(
      topics::kArmCommand);
  auto knot_w = raw.MakeWriter<RawSampleType<msg::KnotConfigurationPubSubType>>(
      topics::kKnots);
  auto req_w = raw.MakeWriter<RawSampleType<msg::GraspRequestPubSubType>>(
      topics::kGraspRequest);
  auto mesh_w = raw.MakeWriter<RawSampleType<msg::PartialMeshPubSubType>>(
      topics::kPartialMesh);
  auto depth_w =
      raw.MakeWriter<RawSampleType<sensor_msgs::msg::ImagePubSubType>>(
          topics::kTipDepth);
  auto info_w =
      raw.MakeWriter<RawSampleType<sensor_msgs::msg::CameraInfoPubSubType>>(
          topics::kTipCameraInfo);
  auto control_w =
      raw.MakeWriter<RawSampleType<msg::ExecutorControlPubSubType>>(
          topics::kExecutorControl);
  WaitForReaders(state_w, cmd_w, knot_w, req_w, depth_w, info_w);
  for (const auto& payload : services::UndecodablePayloads()) {
    for (int k = 0; k < 3; ++k) {  // Reliable topics: each sample arrives.
      knot_w.Write(payload);
      req_w.Write(payload);
      mesh_w.Write(payload);
      control_w.Write(payload);
    }
    RepeatOnBestEffort([&] {
      state_w.Write(payload);
      cmd_w.Write(payload);
      depth_w.Write(payload);
      info_w.Write(payload);
    });
  }
  knot_w.WaitForAcknowledgments(5.0);
  req_w.WaitForAcknowledgments(5.0);
  mesh_w.WaitForAcknowledgments(5.0);
  control_w.WaitForAcknowledgments(5.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return 0;
}

// Samples that decode but are out of range or inconsistent.
int InjectMalformed(const services::NodeOptions& node_options) {
  services::Node node("tendril-inject-garbage", node_options);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto state_w = node.MakeWriter<msg::ArmStatePubSubType>(topics::kArmState);
  auto cmd_w = node.MakeWriter<msg::ArmCommandPubSubType>(topics::kArmCommand);
  auto knot_w =
      node.MakeWriter<msg::KnotConfigurationPubSubType>(topics::kKnots);
  auto req_w =
      node.MakeWriter<msg::GraspRequestPubSubType>(topics::kGraspRequest);
  auto mesh_w =
      node.MakeWriter<msg::PartialMeshPubSubType>(topics::kPartialMesh);
  auto depth_w =
      node.MakeWriter<sensor_msgs::msg::ImagePubSubType>(topics::kTipDepth);
  auto info_w = node.MakeWriter<sensor_msgs::msg::CameraInfoPubSubType>(
      topics::kTipCameraInfo);
  WaitForReaders(state_w, cmd_w, knot_w, req_w, depth_w, info_w);
  auto repeat = [](auto&& write) { RepeatOnBestEffort(write); };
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
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  services::SetLogProgram("tendril-inject-garbage");
  services::NodeArgs node_args;
  services::ArgParser args("tendril-inject-garbage", kUsage);
  node_args.AddTo(&args);
  if (auto code = args.ParseOrExitCode(argc, argv)) return *code;
  try {
    InjectMalformed(node_args.options());
    return InjectUndecodable(node_args.options());
  } catch (const std::exception& e) {
    services::Log(e.what());
    return 1;
  }
}
