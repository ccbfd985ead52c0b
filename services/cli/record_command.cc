// tendril-cli record: every rt/tendril/ topic (or the ones named) into an
// MCAP file until SIGINT or SIGTERM.

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "cli_commands.h"
#include "recorder/mcap_recorder.h"
#include "tendril/mcap/mcap_error.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/log.h"
#include "tendril/services/node.h"
#include "tendril/services/stop_signal.h"

namespace tendril::cli {

namespace {

constexpr const char* kRecordUsage = R"(usage:
  tendril-cli record --out FILE.mcap [TOPIC ...] [--duration S]
                     [--chunk-size BYTES] [--compression zstd|lz4|none]
                     [--zstd-level L] [--max-size BYTES]
                     [--max-duration S] [--no-scene] [--scene SCENE]
                     [--local] [--domain N]
      record every rt/tendril/ topic (also ones that appear later), or the
      TOPICs named (/tendril/arm/state or rt/tendril/arm/state), until
      SIGINT or SIGTERM (or S seconds); prints per-topic counts and lost
      samples at the end; --zstd-level 1 (fastest, the default) to 19
      (smallest); --max-size or --max-duration split the recording into
      self-contained files FILE_0.mcap, FILE_1.mcap, ... (a file ends before
      a message that would take it past BYTES, or S seconds of log time
      after its first message), each with every schema and channel and the
      latest message of every transient-local topic; unless --no-scene,
      the recording also carries the 3D view on /tendril/scene: one
      foxglove.SceneUpdate (JSON) per knot of a requested plan, drawn in
      the scene the request names (or SCENE) with the recorded partial mesh
)";

// This process's CPU time (user, system) in seconds and peak RSS in MB.
void PrintResourceUse(double wall_s) {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const double user = u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec;
  const double system = u.ru_stime.tv_sec + 1e-6 * u.ru_stime.tv_usec;
  std::printf(
      "recorder: CPU %.2f s (user %.2f, system %.2f) over %.2f s wall: %.0f "
      "%% of a core; peak RSS %.1f MB\n",
      user + system, user, system, wall_s,
      wall_s > 0 ? 100.0 * (user + system) / wall_s : 0.0,
      static_cast<double>(u.ru_maxrss) / 1024.0);
}

}  // namespace

int RecordCommand(int argc, char** argv) {
  services::NodeArgs node_args;
  std::string out;
  std::string compression = "zstd";
  double duration = 0;
  long chunk_size = 4 << 20, zstd_level = 1, max_size = 0;
  double max_duration = 0;
  std::vector<std::string> topics;
  bool no_scene = false;
  std::string scene_path;
  services::ArgParser args("tendril-cli record", kRecordUsage);
  node_args.AddTo(&args);
  args.Text("--out", &out);
  args.Require("--out");
  args.Number("--duration", &duration, 0.0, 1e7);
  args.Integer("--chunk-size", &chunk_size, 1024, 1L << 30);
  args.Choice("--compression", &compression, {"zstd", "lz4", "none"});
  args.Integer("--zstd-level", &zstd_level, 1, 19);
  args.Integer("--max-size", &max_size, 4096, 1L << 50);
  args.Number("--max-duration", &max_duration, 0.001, 1e7);
  args.Flag("--no-scene", &no_scene);
  args.Text("--scene", &scene_path);
  args.Positionals(&topics);
  if (auto code = args.ParseOrExitCode(argc, argv, 2)) return *code;
  RecorderOptions options;
  options.out = out;
  options.topics = topics;
  options.node = node_args.options();
  options.writer.compression = compression == "none" ? "" : compression;
  options.writer.chunk_size = static_cast<std::uint64_t>(chunk_size);
  options.writer.zstd_level = static_cast<int>(zstd_level);
  options.writer.library = "tendril-cli record";
  options.max_file_bytes = static_cast<std::uint64_t>(max_size);
  options.max_file_duration_s = max_duration;
  options.scene_view = !no_scene;
  options.scene_path = scene_path;
  try {
    McapRecorder recorder(options);
    services::Log("recording to " + recorder.files().front() +
                  " (SIGINT or SIGTERM to finish)");
    const auto start = std::chrono::steady_clock::now();
    recorder.Run([&] {
      return services::StopRequested() ||
             (duration > 0 && std::chrono::duration<double>(
                                  std::chrono::steady_clock::now() - start)
                                      .count() >= duration);
    });
    std::uint64_t lost_total = 0;
    for (const RecordedTopic& t : recorder.topics()) {
      std::printf("%-36s %8llu msgs  %6llu lost  %s%s  [%s]\n", t.topic.c_str(),
                  static_cast<unsigned long long>(t.messages),
                  static_cast<unsigned long long>(t.lost),
                  t.reliable ? "reliable" : "best_effort",
                  t.transient_local ? " transient_local" : "", t.type.c_str());
      lost_total += t.lost;
    }
    if (!no_scene &&
        (recorder.scene_messages() > 0 || !recorder.scene_notes().empty())) {
      std::printf("%-36s %8u msgs  (the 3D view, foxglove.SceneUpdate)\n",
                  "/tendril/scene", recorder.scene_messages());
      for (const std::string& n : recorder.scene_notes()) {
        std::printf("3D view: %s\n", n.c_str());
      }
    }
    const std::vector<std::string>& files = recorder.files();
    const std::string written = files.size() == 1
                                    ? files.front()
                                    : std::to_string(files.size()) + " files " +
                                          files.front() + " .. " + files.back();
    std::printf("wrote %s (%llu bytes), %llu samples lost\n", written.c_str(),
                static_cast<unsigned long long>(recorder.file_bytes()),
                static_cast<unsigned long long>(lost_total));
    PrintResourceUse(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count());
  } catch (const mcap::McapError& e) {
    services::Log(std::string("record: ") + e.what());
    return 2;
  } catch (const std::exception& e) {
    services::Log(std::string("record: ") + e.what());
    return 2;
  }
  return 0;
}

}  // namespace tendril::cli
