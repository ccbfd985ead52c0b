// The recorder load test's publisher: for a given time, arm states at 200 Hz
// and 640x480 tip camera images at 30 Hz, rgb8 (rt/tendril/tip_camera/color)
// and 32FC1 (rt/tendril/tip_camera/depth), every writer reliable and keep
// all (profiles record_load_state_writer and record_load_image_writer,
// tests/mcap/record_load_profiles.xml). It waits until
// every writer has a matched reader (the recorder), publishes on one thread
// at the rates' ticks, then waits until the reader acknowledged everything.
// Prints "published TOPIC COUNT" per topic (ROS 2 names) and how closely it
// kept the rates. Exit 1 when a write failed, nobody matched or the
// acknowledgements did not come.
//
//   record_load_pub [--duration S] [--state-rate HZ] [--image-rate HZ]
//                   [--width W] [--height H] [--local] [--domain N]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/clock.h"
#include "tendril/services/codec.h"
#include "tendril/services/node.h"

namespace {

using namespace tendril;

constexpr const char* kUsage =
    "usage: record_load_pub [--duration S] [--state-rate HZ] "
    "[--image-rate HZ] [--width W] [--height H] [--local] [--domain N]\n";
constexpr const char* kStateProfile = "record_load_state_writer";
constexpr const char* kImageProfile = "record_load_image_writer";

// A camera-like rgb8 frame: a gradient that moves with the frame, with a
// little noise in the low bits (so it compresses as camera images do, not
// to nothing).
void FillColor(int frame, int width, int height, std::vector<std::uint8_t>* d) {
  std::uint32_t noise = 2463534242u + static_cast<std::uint32_t>(frame);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      noise ^= noise << 13;
      noise ^= noise >> 17;
      noise ^= noise << 5;
      std::uint8_t* p = d->data() + 3 * (y * width + x);
      p[0] = static_cast<std::uint8_t>(((x + frame) & 0xf8) | (noise & 7));
      p[1] = static_cast<std::uint8_t>((y & 0xf8) | ((noise >> 3) & 7));
      p[2] = static_cast<std::uint8_t>(((x + y) / 4) & 0xff);
    }
  }
}

// A depth-like 32FC1 frame: a tilted plane 0.3-0.5 m away, with noise.
void FillDepth(int frame, int width, int height, std::vector<std::uint8_t>* d) {
  std::uint32_t noise = 88675123u + static_cast<std::uint32_t>(frame);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      noise ^= noise << 13;
      noise ^= noise >> 17;
      noise ^= noise << 5;
      const float z = 0.3f +
                      0.2f * static_cast<float>(x + y) / (width + height) +
                      1e-4f * static_cast<float>(noise % 100) +
                      1e-3f * static_cast<float>(frame % 10);
      std::memcpy(d->data() + 4 * (y * width + x), &z, 4);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  double duration_s = 10.0, state_hz = 200.0, image_hz = 30.0;
  long width = 640, height = 480;
  services::NodeArgs node_args;
  services::ArgParser args("record_load_pub", kUsage);
  args.Number("--duration", &duration_s, 0.1, 3600.0);
  args.Number("--state-rate", &state_hz, 1.0, 10000.0);
  args.Number("--image-rate", &image_hz, 0.1, 1000.0);
  args.Integer("--width", &width, 1, 8192);
  args.Integer("--height", &height, 1, 8192);
  node_args.AddTo(&args);
  if (auto code = args.ParseOrExitCode(argc, argv)) return *code;
  services::InstallStopSignals();
  services::Node node("record_load_pub", node_args.options());
  auto state_writer = node.MakeWriter<msg::ArmStatePubSubType>(
      "rt/tendril/arm/state", kStateProfile);
  auto color_writer = node.MakeWriter<sensor_msgs::msg::ImagePubSubType>(
      "rt/tendril/tip_camera/color", kImageProfile);
  auto depth_writer = node.MakeWriter<sensor_msgs::msg::ImagePubSubType>(
      "rt/tendril/tip_camera/depth", kImageProfile);

  // The recorder subscribes to each topic once it discovers the writer.
  const double wait_until = services::MonotonicSeconds() + 60.0;
  while ((state_writer.matched() == 0 || color_writer.matched() == 0 ||
          depth_writer.matched() == 0) &&
         !services::StopRequested()) {
    if (services::MonotonicSeconds() > wait_until) {
      std::fprintf(stderr,
                   "record_load_pub: no reader matched every topic in 60 s "
                   "(state %d, color %d, depth %d)\n",
                   state_writer.matched(), color_writer.matched(),
                   depth_writer.matched());
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  msg::ArmState state;
  state.header().frame_id("world");
  planner::Configuration C(3, {0.1, 5.0, 0.0});
  sensor_msgs::msg::Image color, depth;
  for (auto* im : {&color, &depth}) {
    im->header().frame_id("tip_camera");
    im->height(static_cast<std::uint32_t>(height));
    im->width(static_cast<std::uint32_t>(width));
    im->is_bigendian(0);
  }
  color.encoding("rgb8");
  color.step(static_cast<std::uint32_t>(3 * width));
  color.data().resize(3 * width * height);
  depth.encoding("32FC1");
  depth.step(static_cast<std::uint32_t>(4 * width));
  depth.data().resize(4 * width * height);

  long states = 0, images = 0, failures = 0, late = 0;
  double longest_write_s = 0.0;
  // Writes one sample, timing it; false when DDS refused it.
  auto write = [&longest_write_s](const auto& writer, const auto& sample) {
    const double t0 = services::MonotonicSeconds();
    const bool ok = writer.Write(sample);
    longest_write_s =
        std::max(longest_write_s, services::MonotonicSeconds() - t0);
    return ok;
  };
  const auto start = std::chrono::steady_clock::now();
  const long total_states = std::lround(duration_s * state_hz);
  for (long tick = 0; tick < total_states && !services::StopRequested();
       ++tick) {
    const double t = tick / state_hz;
    const auto due =
        start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                    std::chrono::duration<double>(t));
    if (std::chrono::steady_clock::now() > due + std::chrono::milliseconds(5)) {
      ++late;
    }
    std::this_thread::sleep_until(due);
    const auto stamp = services::ToTimeMsg(services::NowNanoseconds());
    C[0].curvature = 5.0 + std::sin(t);
    state.measured(services::ToMsg(C));
    state.header().stamp(stamp);
    if (write(state_writer, state)) {
      ++states;
    } else {
      if (++failures <= 3) {
        std::fprintf(stderr,
                     "record_load_pub: arm state %ld (at %.3f s) not written\n",
                     tick, t);
      }
    }
    // The images due by this tick.
    while (images < std::lround(std::floor(t * image_hz)) + 1 &&
           images < std::lround(duration_s * image_hz)) {
      FillColor(static_cast<int>(images), static_cast<int>(width),
                static_cast<int>(height), &color.data());
      FillDepth(static_cast<int>(images), static_cast<int>(width),
                static_cast<int>(height), &depth.data());
      color.header().stamp(stamp);
      depth.header().stamp(stamp);
      failures += write(color_writer, color) ? 0 : 1;
      failures += write(depth_writer, depth) ? 0 : 1;
      ++images;
    }
  }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  bool acked = true;
  acked &= state_writer.WaitForAcknowledgments(60.0);
  acked &= color_writer.WaitForAcknowledgments(60.0);
  acked &= depth_writer.WaitForAcknowledgments(60.0);
  std::printf("published /tendril/arm/state %ld\n", states);
  std::printf("published /tendril/tip_camera/color %ld\n", images);
  std::printf("published /tendril/tip_camera/depth %ld\n", images);
  std::printf(
      "record_load_pub: %.2f s: arm state %.1f Hz, images %.1f Hz (%ldx%ld "
      "rgb8 and 32FC1, %.1f MB/s), %ld ticks more than 5 ms late, longest "
      "write "
      "%.1f ms, %ld write failures, %s\n",
      elapsed, states / elapsed, images / elapsed, width, height,
      images * 7.0 * width * height / elapsed / 1e6, late,
      1e3 * longest_write_s, failures,
      acked ? "all acknowledged" : "NOT all acknowledged in 60 s");
  return failures == 0 && acked ? 0 : 1;
}
