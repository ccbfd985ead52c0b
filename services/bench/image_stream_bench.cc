// A tip-camera image stream across processes: one process publishes
// 640x480 rgb8 sensor_msgs/Image samples (stamped with the send time) on a
// camera topic with the sensor QoS profiles, another takes them and
// measures receive - send on the same machine's clock. The subscriber
// prints the latency p50/p90/p99 in microseconds, the frames it got, and
// its CPU time per frame; the publisher its CPU time per frame. With
// --security DIR and identities that may use the topic (e.g. --identity
// sim to publish and cli to subscribe rt/tendril/tip_camera/color), the
// same with DDS Security.
//
//   image_stream_bench sub [--count N] [--local] &
//   image_stream_bench pub [--count N] [--rate HZ] [--local]

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/clock.h"
#include "tendril/services/codec.h"
#include "tendril/services/node.h"

namespace {

using namespace tendril;

constexpr const char* kUsage =
    "usage: image_stream_bench pub|sub [--count N] [--rate HZ] "
    "[--width W] [--height H] [--topic NAME] [--local] [--domain N] "
    "[--security DIR --identity NAME]\n";

// This process's CPU time (user + system) in seconds.
double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec +
         1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "%s", kUsage);
    return 2;
  }
  const std::string mode = argv[1];
  if (mode != "pub" && mode != "sub") {
    std::fprintf(stderr, "image_stream_bench: the mode is pub or sub, not %s\n",
                 mode.c_str());
    return 2;
  }
  long count = 300, width = 640, height = 480;
  double rate_hz = 30.0;
  std::string topic = "rt/tendril/tip_camera/color";
  services::NodeArgs node_args;
  services::ArgParser args("image_stream_bench", kUsage);
  args.Integer("--count", &count, 1, 100000000);
  args.Number("--rate", &rate_hz, 0.1, 1000.0);
  args.Integer("--width", &width, 1, 8192);
  args.Integer("--height", &height, 1, 8192);
  args.Text("--topic", &topic);
  node_args.AddTo(&args);
  if (auto code = args.ParseOrExitCode(argc, argv, 2)) return *code;
  services::InstallStopSignals();
  services::Node node("image_stream_bench", node_args.options());
  if (mode == "pub") {
    auto writer = node.MakeWriter<sensor_msgs::msg::ImagePubSubType>(
        topic, "sensor_writer");
    while (writer.matched() == 0 && !services::StopRequested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    sensor_msgs::msg::Image image;
    image.header().frame_id("tip_camera");
    image.height(height);
    image.width(width);
    image.encoding("rgb8");
    image.is_bigendian(0);
    image.step(3 * width);
    std::vector<std::uint8_t> pixels(3 * width * height);
    for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = i * 131 % 251;
    image.data(pixels);
    const auto period = std::chrono::duration<double>(1.0 / rate_hz);
    auto next = std::chrono::steady_clock::now();
    const double cpu0 = CpuSeconds();
    for (long i = 0; i < count && !services::StopRequested(); ++i) {
      image.data()[0] = static_cast<std::uint8_t>(i);
      image.header().stamp(services::ToTimeMsg(services::NowNanoseconds()));
      writer.Write(image);
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          period);
      std::this_thread::sleep_until(next);
    }
    std::printf("published %ld frames of %ldx%ld rgb8: CPU %.0f us/frame\n",
                count, width, height, 1e6 * (CpuSeconds() - cpu0) / count);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    return 0;
  }
  auto reader = node.MakeReader<sensor_msgs::msg::ImagePubSubType>(
      topic, "sensor_reader");
  std::vector<double> us;
  sensor_msgs::msg::Image image;
  double cpu0 = 0.0;
  // Until every frame came, or 3 s without one once the stream began.
  double last_s = services::MonotonicSeconds();
  while (static_cast<long>(us.size()) < count && !services::StopRequested()) {
    if (!reader.Take(&image, 0.5)) {
      if (!us.empty() && services::MonotonicSeconds() - last_s > 3.0) break;
      continue;
    }
    if (us.empty()) cpu0 = CpuSeconds();
    last_s = services::MonotonicSeconds();
    us.push_back(1e-3 * double(services::NowNanoseconds() -
                               services::FromTimeMsg(image.header().stamp())));
  }
  if (us.empty()) {
    std::fprintf(stderr, "image_stream_bench: no frame came\n");
    return 1;
  }
  const double cpu_per_frame =
      us.size() > 1 ? 1e6 * (CpuSeconds() - cpu0) / (us.size() - 1) : 0.0;
  const size_t got = us.size();
  std::sort(us.begin(), us.end());
  auto q = [&](double f) {
    return us[std::min(us.size() - 1, size_t(f * us.size()))];
  };
  std::printf(
      "image latency over %zu of %ld frames: p50 %.1f us, p90 %.1f us, p99 "
      "%.1f us; subscriber CPU %.0f us/frame\n",
      got, count, q(0.5), q(0.9), q(0.99), cpu_per_frame);
  return 0;
}
