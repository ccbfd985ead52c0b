// Write throughput of McapWriter: MB/s of message payload into zstd level-1
// chunks (the recorder's default), for camera-like images, depth-like
// floats, small arm-state messages and incompressible data. The file goes
// to $TMPDIR (or /tmp); set TENDRIL_BENCH_DIR to measure another disk.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "tendril/mcap/crc32.h"
#include "tendril/mcap/mcap_writer.h"

namespace {

using tendril::mcap::McapWriter;
using tendril::mcap::McapWriterOptions;

std::string BenchPath() {
  const char* dir = std::getenv("TENDRIL_BENCH_DIR");
  if (dir == nullptr) dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr ? dir : "/tmp") + "/tendril_mcap_bench_" +
         std::to_string(::getpid()) + ".mcap";
}

// A 640x480 rgb8 frame: smooth shading plus sensor noise (seeded).
std::vector<std::uint8_t> RgbFrame(int index) {
  std::mt19937 rng(index);
  std::vector<std::uint8_t> d(640 * 480 * 3);
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      const int noise = static_cast<int>(rng() % 7) - 3;
      std::uint8_t* p = &d[(y * 640 + x) * 3];
      p[0] = static_cast<std::uint8_t>(
          std::clamp((x + index) / 3 + noise, 0, 255));
      p[1] = static_cast<std::uint8_t>(std::clamp(y / 2 + noise, 0, 255));
      p[2] = static_cast<std::uint8_t>(std::clamp(128 + noise, 0, 255));
    }
  }
  return d;
}

// A 640x480 32FC1 depth frame: a tilted plane with noise.
std::vector<std::uint8_t> DepthFrame(int index) {
  std::mt19937 rng(1000 + index);
  std::normal_distribution<float> noise(0.f, 0.002f);
  std::vector<std::uint8_t> d(640 * 480 * 4);
  for (int i = 0; i < 640 * 480; ++i) {
    const float z =
        0.5f + 0.0005f * (i % 640) + 0.0003f * (i / 640) + noise(rng);
    std::memcpy(&d[i * 4], &z, 4);
  }
  return d;
}

void RunWrite(benchmark::State& state,
              const std::vector<std::vector<std::uint8_t>>& payloads,
              const std::string& compression) {
  const std::string path = BenchPath();
  McapWriterOptions o;
  o.compression = compression;
  o.zstd_level = 1;
  std::uint64_t bytes = 0;
  {
    McapWriter w(path, o);
    const auto s = w.AddSchema("sensor_msgs/msg/Image", "ros2msg",
                               std::string("uint8[] data"));
    const auto c = w.AddChannel(s, "/tendril/camera/image", "cdr", {});
    std::uint32_t i = 0;
    for (auto _ : state) {
      const auto& p = payloads[i % payloads.size()];
      w.WriteMessage(c, i, i * 1000, i * 1000, p);
      bytes += p.size();
      ++i;
    }
    w.Close();
    state.counters["file_MB"] = w.stats().file_bytes / 1e6;
    state.counters["ratio"] =
        static_cast<double>(w.stats().payload_bytes) / w.stats().file_bytes;
  }
  ::unlink(path.c_str());
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}

void BM_WriteRgbZstd1(benchmark::State& state) {
  static const std::vector<std::vector<std::uint8_t>> frames = {
      RgbFrame(0), RgbFrame(1), RgbFrame(2), RgbFrame(3)};
  RunWrite(state, frames, "zstd");
}
BENCHMARK(BM_WriteRgbZstd1)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(1.0)
    ->UseRealTime();

void BM_WriteDepthZstd1(benchmark::State& state) {
  static const std::vector<std::vector<std::uint8_t>> frames = {
      DepthFrame(0), DepthFrame(1), DepthFrame(2), DepthFrame(3)};
  RunWrite(state, frames, "zstd");
}
BENCHMARK(BM_WriteDepthZstd1)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(1.0)
    ->UseRealTime();

void BM_WriteArmStateZstd1(benchmark::State& state) {
  // 200-byte CDR-like messages: doubles that change slowly.
  std::vector<std::vector<std::uint8_t>> msgs;
  for (int k = 0; k < 64; ++k) {
    std::vector<std::uint8_t> m(200);
    for (int j = 0; j < 25; ++j) {
      const double v = std::sin(0.01 * k + j);
      std::memcpy(&m[j * 8], &v, 8);
    }
    msgs.push_back(m);
  }
  RunWrite(state, msgs, "zstd");
}
BENCHMARK(BM_WriteArmStateZstd1)->MinTime(1.0)->UseRealTime();

void BM_WriteRandomZstd1(benchmark::State& state) {
  std::mt19937 rng(3);
  std::vector<std::uint8_t> d(1 << 20);
  for (auto& b : d) b = static_cast<std::uint8_t>(rng());
  RunWrite(state, {d}, "zstd");
}
BENCHMARK(BM_WriteRandomZstd1)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(1.0)
    ->UseRealTime();

void BM_WriteRgbLz4(benchmark::State& state) {
  static const std::vector<std::vector<std::uint8_t>> frames = {
      RgbFrame(0), RgbFrame(1), RgbFrame(2), RgbFrame(3)};
  RunWrite(state, frames, "lz4");
}
BENCHMARK(BM_WriteRgbLz4)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(1.0)
    ->UseRealTime();

// The CRC-32 alone (every chunk is checksummed before compression and the
// written bytes again for the data section CRC).
void BM_Crc32(benchmark::State& state) {
  std::vector<std::uint8_t> d(1 << 20);
  std::mt19937 rng(5);
  for (auto& b : d) b = static_cast<std::uint8_t>(rng());
  for (auto _ : state) {
    benchmark::DoNotOptimize(tendril::mcap::ComputeCrc32(d.data(), d.size()));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * d.size()));
}
BENCHMARK(BM_Crc32)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
