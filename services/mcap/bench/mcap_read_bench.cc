// Read cost of McapReader on a recording: Open plus one ForEachMessage
// pass, with chunks checked in Open (check_chunks_on_open, every chunk
// decompressed twice) and in ForEachMessage (once, with the next chunks
// decompressed on a second thread or, prefetch_chunks off, not), alternated
// in one run.
// Prints every repetition and the medians of wall and CPU time.
//
//   mcap_read_bench [FILE.mcap]
//
// Without FILE, it writes $TMPDIR/tendril_mcap_read_bench_PID.mcap: the
// committed tests/data/teapot_u_grasp.mcap's messages repeated
// TENDRIL_BENCH_REPEAT times (default 150, about 500 MB) with shifted log
// times, with the recorder's writer options (zstd level 1, 4 MiB chunks).
// TENDRIL_BENCH_REPS sets the repetitions per mode (default 5).

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "tendril/mcap/mcap_error.h"
#include "tendril/mcap/mcap_reader.h"
#include "tendril/mcap/mcap_writer.h"

namespace {

using tendril::mcap::McapError;
using tendril::mcap::McapReader;
using tendril::mcap::McapReaderOptions;
using tendril::mcap::McapWriter;
using tendril::mcap::MessageView;

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::atoi(v) : fallback;
}

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

double CpuSeconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec +
         1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Writes `repeat` copies of `source`'s messages to `path`.
void WriteRepeated(const std::string& source, const std::string& path,
                   int repeat) {
  const McapReader in = McapReader::Open(source);
  McapWriter out(path, {});
  std::map<std::uint16_t, std::uint16_t> schema_ids, channel_ids;
  for (const auto& [id, s] : in.schemas()) {
    schema_ids[id] = out.AddSchema(s.name, s.encoding, s.data);
  }
  for (const auto& [id, c] : in.channels()) {
    channel_ids[id] =
        out.AddChannel(c.schema_id == 0 ? 0 : schema_ids.at(c.schema_id),
                       c.topic, c.message_encoding, c.metadata);
  }
  const std::uint64_t span = in.statistics().message_end_time -
                             in.statistics().message_start_time + 1000000;
  for (int k = 0; k < repeat; ++k) {
    in.ForEachMessage([&](const MessageView& m) {
      out.WriteMessage(channel_ids.at(m.channel_id), m.sequence,
                       m.log_time + k * span, m.publish_time + k * span,
                       m.data);
    });
  }
  out.Close();
}

struct Run {
  double open_s = 0, read_s = 0, cpu_s = 0;
  std::uint64_t messages = 0, payload = 0;
  std::size_t deferred = 0;
};

// The reader's modes the bench alternates.
struct Mode {
  const char* name;
  bool check_on_open;
  bool prefetch;
};
constexpr Mode kModes[] = {{"check_chunks_on_open", true, true},
                           {"deferred", false, true},
                           {"deferred, no prefetch", false, false}};
constexpr int kNumModes = 3;

Run ReadOnce(const std::string& path, const Mode& mode) {
  McapReaderOptions options;
  options.check_chunks_on_open = mode.check_on_open;
  options.prefetch_chunks = mode.prefetch;
  const double cpu0 = CpuSeconds();
  const auto t0 = std::chrono::steady_clock::now();
  const McapReader r = McapReader::Open(path, options);
  const auto t1 = std::chrono::steady_clock::now();
  Run run;
  std::uint64_t touch = 0;
  r.ForEachMessage([&](const MessageView& m) {
    ++run.messages;
    run.payload += m.data.size();
    if (!m.data.empty()) touch += m.data[m.data.size() / 2];
  });
  const auto t2 = std::chrono::steady_clock::now();
  run.open_s = std::chrono::duration<double>(t1 - t0).count();
  run.read_s = std::chrono::duration<double>(t2 - t1).count();
  run.cpu_s = CpuSeconds() - cpu0;
  run.deferred = r.deferred_chunk_count();
  if (touch == 42) std::printf(" ");  // keep the reads
  return run;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::string path;
    bool made = false;
    if (argc > 1) {
      path = argv[1];
    } else {
      const char* dir = std::getenv("TMPDIR");
      path = std::string(dir != nullptr ? dir : "/tmp") +
             "/tendril_mcap_read_bench_" + std::to_string(::getpid()) + ".mcap";
      const int repeat = EnvInt("TENDRIL_BENCH_REPEAT", 150);
      const auto t0 = std::chrono::steady_clock::now();
      WriteRepeated(
          std::string(TENDRIL_SOURCE_DIR) + "/tests/data/teapot_u_grasp.mcap",
          path, repeat);
      made = true;
      std::printf(
          "wrote %s: teapot_u_grasp.mcap x %d in %.1f s\n", path.c_str(),
          repeat,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
              .count());
    }
    const double mb = std::filesystem::file_size(path) / 1e6;
    const int reps = EnvInt("TENDRIL_BENCH_REPS", 5);
    std::printf("file %.1f MB; load average before: %s\n", mb,
                LoadAverage().c_str());
    ReadOnce(path, kModes[1]);  // page cache warm-up, not counted
    std::vector<double> open[kNumModes], read[kNumModes], total[kNumModes],
        cpu[kNumModes];
    Run last[kNumModes];
    for (int i = 0; i < reps; ++i) {
      for (int mode = 0; mode < kNumModes; ++mode) {
        const Run r = ReadOnce(path, kModes[mode]);
        open[mode].push_back(r.open_s);
        read[mode].push_back(r.read_s);
        total[mode].push_back(r.open_s + r.read_s);
        cpu[mode].push_back(r.cpu_s);
        last[mode] = r;
        std::printf(
            "rep %d %-22s open %6.3f s  ForEachMessage %6.3f s  total %6.3f "
            "s  cpu %6.3f s\n",
            i, kModes[mode].name, r.open_s, r.read_s, r.open_s + r.read_s,
            r.cpu_s);
      }
    }
    for (int mode = 1; mode < kNumModes; ++mode) {
      if (last[0].messages != last[mode].messages ||
          last[0].payload != last[mode].payload) {
        std::printf("MISMATCH: %lu vs %lu messages (%s)\n",
                    static_cast<unsigned long>(last[0].messages),
                    static_cast<unsigned long>(last[mode].messages),
                    kModes[mode].name);
        return 1;
      }
    }
    std::printf("%lu messages, %.1f MB payload, %zu chunks deferred\n",
                static_cast<unsigned long>(last[1].messages),
                last[1].payload / 1e6, last[1].deferred);
    for (int mode = 0; mode < kNumModes; ++mode) {
      const double t = Median(total[mode]);
      std::printf(
          "median %-22s open %6.3f s  ForEachMessage %6.3f s  total %6.3f s "
          "(%.0f MB/s of file)  cpu %6.3f s\n",
          kModes[mode].name, Median(open[mode]), Median(read[mode]), t, mb / t,
          Median(cpu[mode]));
    }
    std::printf("deferred / check_chunks_on_open total: %.2f\n",
                Median(total[1]) / Median(total[0]));
    std::printf("deferred: prefetch / no prefetch total: %.2f\n",
                Median(total[1]) / Median(total[2]));
    std::printf("load average after: %s\n", LoadAverage().c_str());
    if (made) std::filesystem::remove(path);
  } catch (const McapError& e) {
    std::fprintf(stderr, "mcap_read_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
