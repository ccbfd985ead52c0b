// tendril-sim: the world for development and tests. Loads a scene, moves the
// arm toward the commanded setpoint under per-section rate limits, and
// publishes the measured arm state (200 Hz by default) and the tip camera's
// colour and depth images with its camera info (15 Hz by default, ray cast
// from the tip frame against the target, the obstacles and the arm). Bad
// commands are logged and dropped.

#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/msg/SimPubSubTypes.h"
#include "tendril/perception/depth_noise_model.h"
#include "tendril/perception/tip_camera_renderer.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/codec.h"
#include "tendril/services/log.h"
#include "tendril/services/node.h"
#include "tendril/services/rate_loop.h"
#include "tendril/services/scene_file.h"
#include "tendril/services/supervision.h"
#include "tendril/sim/sim_core.h"

namespace {

using namespace tendril;
namespace topics = services::topics;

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
  --depth-noise A,B  Gaussian depth noise, sigma A metres + B x depth
                   (0.001,0.003; 0,0 for none)
  --pose-noise L,A on the reported arm state, per section: sigma L metres
                   on the length, A radians on the bend (0,0)
  --noise-seed N   seed of both noises                        (1)
  --local          keep DDS traffic on this machine
  --domain N       DDS domain id
  --profile NAME   participant profile (default TENDRIL_PARTICIPANT)
  --security DIR   DDS Security files of deploy/pki.sh (TENDRIL_SECURITY)
  --identity NAME  whose files in DIR (default: this service's)
  -h, --help
)";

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

// The DDS side of the simulator: commands in; SimCore; arm state, camera
// frames and contacts out.
// Two numbers "A,B", each finite and >= 0; nullopt otherwise.
std::optional<std::pair<double, double>> ParsePair(const std::string& text) {
  const size_t comma = text.find(',');
  if (comma == std::string::npos) return std::nullopt;
  const auto a = services::ParseNumber(text.substr(0, comma));
  const auto b = services::ParseNumber(text.substr(comma + 1));
  if (!a || !b || *a < 0.0 || *b < 0.0) return std::nullopt;
  return std::make_pair(*a, *b);
}

int Run(const planner::Scene& scene, const sim::SimCoreOptions& options,
        double camera_rate, const perception::DepthNoiseOptions& depth_noise,
        const sim::ArmStateNoiseOptions& state_noise,
        const services::NodeOptions& node_options) {
  sim::SimCore arm(scene, options);
  perception::DepthNoiseModel noise(depth_noise);
  sim::ArmStateNoise reported(scene.arm, state_noise);
  services::Node node("tendril-sim", node_options);
  auto commands =
      node.MakeReader<msg::ArmCommandPubSubType>(topics::kArmCommand);
  auto states = node.MakeWriter<msg::ArmStatePubSubType>(topics::kArmState);
  auto color =
      node.MakeWriter<sensor_msgs::msg::ImagePubSubType>(topics::kTipColor);
  auto depth =
      node.MakeWriter<sensor_msgs::msg::ImagePubSubType>(topics::kTipDepth);
  auto info = node.MakeWriter<sensor_msgs::msg::CameraInfoPubSubType>(
      topics::kTipCameraInfo);
  auto contacts_writer =
      node.MakeWriter<msg::ArmContactsPubSubType>(topics::kSimContacts);
  std::unique_ptr<perception::TipCameraRenderer> renderer;
  if (camera_rate > 0.0 && scene.camera.present) {
    renderer = std::make_unique<perception::TipCameraRenderer>(scene);
  }
  double next_contacts = services::MonotonicSeconds();
  double next_frame = next_contacts;
  bool colliding = false;
  services::Log("scene " + scene.name + ": publishing arm state");
  services::RateLoop loop(options.rate_hz);
  services::NotifyReady("publishing arm state");
  do {
    services::NotifyAlive();
    msg::ArmCommand cmd;
    while (commands.Take(&cmd)) {
      try {
        arm.OnCommand(services::FromMsg(cmd.setpoint(), scene.arm),
                      cmd.sequence_number());
      } catch (const services::CodecError& e) {
        services::Log(std::string("dropped a bad command: ") + e.what());
      }
    }
    arm.Step();
    for (const std::string& line : arm.TakeLog()) services::Log(line);
    msg::ArmState state;
    state.header().stamp(services::ToTimeMsg(services::NowNanoseconds()));
    state.header().frame_id("arm");
    state.measured(services::ToMsg(reported.Apply(arm.measured())));
    state.insertion(arm.insertion());
    states.Write(state);
    const double now = services::MonotonicSeconds();
    if (now >= next_contacts) {
      next_contacts += 0.05;
      msg::ArmContacts report;
      if (arm.in()) {
        const planner::FeasibilityResult seen = arm.Observe();
        report = services::ToContactsMsg(scene, seen);
        if (!seen.feasible && !colliding) {
          services::Logf("collision observed: section %d",
                         seen.first_infeasible_section + 1);
        }
        colliding = !seen.feasible;
      }
      report.header(state.header());
      report.header().frame_id("world");
      contacts_writer.Write(report);
    }
    if (renderer && now >= next_frame) {
      next_frame += 1.0 / camera_rate;
      perception::CameraFrame frame =
          renderer->Render(arm.measured(), arm.insertion());
      noise.Apply(&frame.depth);
      PublishFrame(frame, renderer->intrinsics(), state.header(), color, depth,
                   info);
    }
  } while (loop.Sleep());
  services::Log("stopping");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  services::SetLogProgram("tendril-sim");
  std::string scene_path;
  sim::SimCoreOptions o;
  double camera_rate = 15.0;
  std::string depth_noise_text = "0.001,0.003", pose_noise_text = "0,0";
  long noise_seed = 1;
  services::NodeArgs node_args;
  services::ArgParser args("tendril-sim", kUsage);
  args.Text("--scene", &scene_path);
  args.Require("--scene");
  args.Number("--rate", &o.rate_hz, 1.0, 10000.0);
  args.Number("--camera-rate", &camera_rate, 0.0, 1000.0);
  args.Number("--speed-scale", &o.speed_scale, 1e-3, 1000.0);
  args.Number("--insertion", &o.insertion_m, 0.0, 10.0);
  args.Number("--insertion-speed", &o.insertion_speed_mps, 1e-4, 100.0);
  args.Text("--depth-noise", &depth_noise_text);
  args.Text("--pose-noise", &pose_noise_text);
  args.Integer("--noise-seed", &noise_seed, 0, 1L << 62);
  node_args.AddTo(&args);
  if (auto code = args.ParseOrExitCode(argc, argv)) return *code;
  const auto depth_pair = ParsePair(depth_noise_text);
  if (!depth_pair) {
    services::Log(
        "--depth-noise needs A,B: two numbers >= 0 (metres, and a "
        "fraction of depth), got '" +
        depth_noise_text + "'");
    return 2;
  }
  const auto pose_pair = ParsePair(pose_noise_text);
  if (!pose_pair) {
    services::Log(
        "--pose-noise needs L,A: two numbers >= 0 (metres on each "
        "section's length, radians on its bend), got '" +
        pose_noise_text + "'");
    return 2;
  }
  perception::DepthNoiseOptions depth_noise;
  depth_noise.depth_sigma = depth_pair->first;
  depth_noise.depth_sigma_per_metre = depth_pair->second;
  depth_noise.seed = static_cast<std::uint64_t>(noise_seed);
  sim::ArmStateNoiseOptions state_noise;
  state_noise.length_sigma = pose_pair->first;
  state_noise.bend_sigma = pose_pair->second;
  state_noise.seed = static_cast<std::uint64_t>(noise_seed) + 1;
  const std::optional<planner::Scene> scene =
      services::LoadSceneOrLog(scene_path);
  if (!scene) return 2;
  services::InstallStopSignals();
  try {
    return Run(*scene, o, camera_rate, depth_noise, state_noise,
               node_args.options());
  } catch (const std::exception& e) {
    services::Log(e.what());
    return 1;
  }
}
