// tendril-sim: the world for development and tests. Loads a scene, moves the
// arm toward the commanded setpoint under per-section rate limits, and
// publishes the measured arm state (200 Hz by default) and the tip camera's
// colour and depth images with its camera info (15 Hz by default, ray cast
// from the tip frame against the target, the obstacles and the arm). Bad
// commands are logged and dropped.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "tendril/executor/setpoint_streamer.h"
#include "tendril/geometry/feasibility_checker.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/msg/SimPubSubTypes.h"
#include "tendril/perception/tip_camera_renderer.h"
#include "tendril/services/codec.h"
#include "tendril/services/node.h"
#include "tendril/services/topics.h"

namespace {

using namespace tendril;

constexpr const char* kUsage = R"(usage: tendril-sim --scene SCENE [options]

Simulates the arm of SCENE: follows rt/tendril/arm/command, publishes
rt/tendril/arm/state, the tip camera, and rt/tendril/sim/contacts (the
contacts and collisions it observes, 20 Hz). The contracted arm first slides in along its base
axis (an insertion stage) to C0, its camera looking ahead; commands are
dropped until it is in.

options:
  --scene FILE     the scene                                  (required)
  --rate HZ        arm state rate                             (200)
  --camera-rate HZ tip camera rate, 0 for none                (15)
  --speed-scale S  the arm's rate limits relative to the executor's (1.5)
  --insertion M    slide in over M metres before C0, 0 for none (0.3)
  --insertion-speed V  metres per second of the slide         (0.2)
  --local          keep DDS traffic on this machine
  --domain N       DDS domain id
  -h, --help
)";

void Log(const char* fmt, const std::string& text) {
  std::fprintf(stderr, "tendril-sim: ");
  std::fprintf(stderr, fmt, text.c_str());
  std::fprintf(stderr, "\n");
}

// The frame as sensor_msgs/Image (rgb8 and 32FC1) and CameraInfo.
void PublishFrame(const perception::CameraFrame& f,
                  const perception::CameraIntrinsics& k,
                  const std_msgs::msg::Header& arm_header,
                  const services::Writer<sensor_msgs::msg::Image>& color,
                  const services::Writer<sensor_msgs::msg::Image>& depth,
                  const services::Writer<sensor_msgs::msg::CameraInfo>& info) {
  std_msgs::msg::Header header = arm_header;
  header.frame_id("tip_camera");
  sensor_msgs::msg::Image c;
  c.header(header);
  c.height(f.height);
  c.width(f.width);
  c.encoding("rgb8");
  c.is_bigendian(0);
  c.step(3 * f.width);
  c.data(f.rgb);
  color.Write(c);
  sensor_msgs::msg::Image d;
  d.header(header);
  d.height(f.height);
  d.width(f.width);
  d.encoding("32FC1");
  d.is_bigendian(0);
  d.step(4 * f.width);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(f.depth.data());
  d.data(std::vector<std::uint8_t>(bytes, bytes + 4 * f.depth.size()));
  depth.Write(d);
  sensor_msgs::msg::CameraInfo ci;
  ci.header(header);
  ci.height(f.height);
  ci.width(f.width);
  ci.distortion_model("plumb_bob");
  ci.d(std::vector<double>(5, 0.0));
  ci.k({k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1});
  ci.r({1, 0, 0, 0, 1, 0, 0, 0, 1});
  ci.p({k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0});
  info.Write(ci);
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_path;
  double rate = 200.0, speed_scale = 1.5, camera_rate = 15.0;
  double insertion = 0.3, insertion_speed = 0.2;
  services::NodeOptions node_options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--scene" && i + 1 < argc) {
      scene_path = argv[++i];
    } else if ((a == "--rate" || a == "--speed-scale" || a == "--camera-rate" ||
                a == "--insertion" || a == "--insertion-speed") &&
               i + 1 < argc) {
      char* end = nullptr;
      const double v = std::strtod(argv[++i], &end);
      const bool zero_ok = a == "--camera-rate" || a == "--insertion";
      if (*end != '\0' || !(v > 0.0 || (zero_ok && v == 0.0)) ||
          !std::isfinite(v)) {
        Log("%s needs a positive number", a);
        return 2;
      }
      (a == "--rate"              ? rate
       : a == "--camera-rate"     ? camera_rate
       : a == "--insertion"       ? insertion
       : a == "--insertion-speed" ? insertion_speed
                                  : speed_scale) = v;
    } else if (std::string error; services::ParseNodeOption(
                   &i, argc, argv, &node_options, &error)) {
      if (!error.empty()) return Log("%s", error), 2;
    } else {
      Log("unknown argument %s (see --help)", a);
      return 2;
    }
  }
  if (scene_path.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  planner::Scene scene;
  try {
    scene = planner::LoadScene(scene_path);
  } catch (const std::exception& e) {
    Log("%s", e.what());
    return 2;
  }
  executor::SectionRateLimit limit;
  limit.length *= speed_scale;
  limit.curvature *= speed_scale;
  limit.phi *= speed_scale;
  executor::SetpointStreamer arm(
      scene.arm,
      std::vector<executor::SectionRateLimit>(scene.arm.num_sections(), limit));
  arm.Reset(scene.initial);

  services::InstallStopSignals();
  try {
    services::Node node("tendril-sim", node_options);
    auto commands = node.MakeReader<msg::ArmCommandPubSubType>(
        services::topics::kArmCommand, "command_reader");
    auto states = node.MakeWriter<msg::ArmStatePubSubType>(
        services::topics::kArmState, "sensor_writer");
    auto color = node.MakeWriter<sensor_msgs::msg::ImagePubSubType>(
        services::topics::kTipColor, "sensor_writer");
    auto depth = node.MakeWriter<sensor_msgs::msg::ImagePubSubType>(
        services::topics::kTipDepth, "sensor_writer");
    auto info = node.MakeWriter<sensor_msgs::msg::CameraInfoPubSubType>(
        services::topics::kTipCameraInfo, "sensor_writer");
    auto contacts_writer = node.MakeWriter<msg::ArmContactsPubSubType>(
        services::topics::kSimContacts, "sensor_writer");
    const planner::FeasibilityChecker checker(scene);
    planner::FeasibilityRequest contact_request;
    contact_request.compute_contacts = true;
    double next_contacts = services::MonotonicSeconds();
    bool colliding = false;
    std::unique_ptr<perception::TipCameraRenderer> renderer;
    if (camera_rate > 0.0 && scene.camera.present) {
      renderer = std::make_unique<perception::TipCameraRenderer>(scene);
    }
    double next_frame = services::MonotonicSeconds();
    Log("scene %s: publishing arm state", scene.name);
    const auto period = std::chrono::duration<double>(1.0 / rate);
    auto next_tick = std::chrono::steady_clock::now();
    std::uint64_t last_sequence = 0;
    bool any = false;
    if (insertion > 0.0) Log("sliding in over %s m", std::to_string(insertion));
    while (!services::StopRequested()) {
      msg::ArmCommand cmd;
      while (commands.Take(&cmd)) {
        if (insertion > 0.0) continue;  // Not in yet: the arm holds C0.
        try {
          const planner::Configuration target =
              services::FromMsg(cmd.setpoint(), scene.arm);
          if (any && cmd.sequence_number() <= last_sequence) continue;
          last_sequence = cmd.sequence_number();
          any = true;
          const planner::Configuration now = arm.setpoint();
          arm.Reset(now);
          arm.Push(target);
        } catch (const services::CodecError& e) {
          Log("dropped a bad command: %s", e.what());
        }
      }
      arm.Step(period.count());
      if (insertion > 0.0) {
        insertion = std::max(0.0, insertion - insertion_speed * period.count());
        if (insertion == 0.0) Log("%s", "in: the arm is at C0");
      }
      msg::ArmState state;
      state.header().stamp(services::ToTimeMsg(services::NowNanoseconds()));
      state.header().frame_id("arm");
      state.measured(services::ToMsg(arm.setpoint()));
      state.insertion(insertion);
      states.Write(state);
      if (services::MonotonicSeconds() >= next_contacts) {
        next_contacts += 0.05;
        msg::ArmContacts report;
        if (insertion == 0.0) {
          const planner::FeasibilityResult seen =
              checker.Check(arm.setpoint(), contact_request);
          report = services::ToContactsMsg(scene, seen);
          if (!seen.feasible && !colliding) {
            Log("collision observed: section %s",
                std::to_string(seen.first_infeasible_section + 1));
          }
          colliding = !seen.feasible;
        }
        report.header(state.header());
        report.header().frame_id("world");
        contacts_writer.Write(report);
      }
      if (renderer && services::MonotonicSeconds() >= next_frame) {
        next_frame += 1.0 / camera_rate;
        PublishFrame(renderer->Render(arm.setpoint(), insertion),
                     renderer->intrinsics(), state.header(), color, depth,
                     info);
      }
      next_tick +=
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
              period);
      std::this_thread::sleep_until(next_tick);
    }
    Log("%s", "stopping");
  } catch (const std::exception& e) {
    Log("%s", e.what());
    return 1;
  }
  return 0;
}
