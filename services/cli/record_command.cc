// tendril-cli record: every rt/tendril/ topic (or the ones named) into an
// MCAP file until SIGINT or SIGTERM.

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "cli_commands.h"
#include "recorder/mcap_player.h"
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
                     [--local] [--domain N]
      record every rt/tendril/ topic (also ones that appear later), or the
      TOPICs named (/tendril/arm/state or rt/tendril/arm/state), until
      SIGINT or SIGTERM (or S seconds); prints per-topic counts and lost
      samples at the end
  tendril-cli play FILE.mcap [--topics T ...] [--rate R]
                   [--wait-for-subscribers N] [--wait-timeout S]
                   [--local] [--domain N]
      republish a recording on DDS with its recorded QoS, in log-time
      order at the recorded timing scaled by R; with N, first wait until
      every played topic has N matched readers; waits for reliable samples
      to be acknowledged before exiting
)";

}  // namespace

int RecordCommand(int argc, char** argv) {
  services::NodeArgs node_args;
  std::string out;
  std::string compression = "zstd";
  double duration = 0;
  long chunk_size = 4 << 20;
  std::vector<std::string> topics;
  services::ArgParser args("tendril-cli record", kRecordUsage);
  node_args.AddTo(&args);
  args.Text("--out", &out);
  args.Require("--out");
  args.Number("--duration", &duration, 0.0, 1e7);
  args.Integer("--chunk-size", &chunk_size, 1024, 1L << 30);
  args.Choice("--compression", &compression, {"zstd", "lz4", "none"});
  args.Positionals(&topics);
  if (auto code = args.ParseOrExitCode(argc, argv, 2)) return *code;
  RecorderOptions options;
  options.out = out;
  options.topics = topics;
  options.node = node_args.options();
  options.writer.compression = compression == "none" ? "" : compression;
  options.writer.chunk_size = static_cast<std::uint64_t>(chunk_size);
  options.writer.library = "tendril-cli record";
  try {
    McapRecorder recorder(options);
    services::Log("recording to " + out + " (SIGINT or SIGTERM to finish)");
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
    std::printf("wrote %s (%llu bytes), %llu samples lost\n", out.c_str(),
                static_cast<unsigned long long>(recorder.file_bytes()),
                static_cast<unsigned long long>(lost_total));
  } catch (const mcap::McapError& e) {
    services::Log(std::string("record: ") + e.what());
    return 2;
  } catch (const std::exception& e) {
    services::Log(std::string("record: ") + e.what());
    return 2;
  }
  return 0;
}

int PlayCommand(int argc, char** argv) {
  services::NodeArgs node_args;
  std::vector<std::string> positionals;
  std::vector<std::string> topics;
  double rate = 1.0, wait_timeout = 30.0;
  long wait_for = 0;
  services::ArgParser args("tendril-cli play", kRecordUsage);
  node_args.AddTo(&args);
  args.Repeated("--topics", &topics);
  args.Number("--rate", &rate, 1e-3, 1e3);
  args.Integer("--wait-for-subscribers", &wait_for, 0, 1000);
  args.Number("--wait-timeout", &wait_timeout, 0.0, 86400.0);
  args.Positionals(&positionals);
  if (auto code = args.ParseOrExitCode(argc, argv, 2)) return *code;
  if (positionals.size() != 1) {
    services::Log("play needs one FILE.mcap");
    return 2;
  }
  PlayerOptions options;
  options.file = positionals[0];
  options.topics = topics;
  options.rate = rate;
  options.wait_for_subscribers = static_cast<int>(wait_for);
  options.wait_timeout_s = wait_timeout;
  options.node = node_args.options();
  try {
    McapPlayer player(options);
    const PlayResult r = player.Play([] { return services::StopRequested(); });
    for (const auto& [topic, n] : r.per_topic) {
      std::printf("%-36s %8llu published\n", topic.c_str(),
                  static_cast<unsigned long long>(n));
    }
    std::printf("published %llu samples%s%s\n",
                static_cast<unsigned long long>(r.published),
                r.refused > 0 ? ", some refused by DDS" : "",
                r.all_acknowledged
                    ? ""
                    : "; not every reliable sample was acknowledged");
    return r.refused == 0 && r.all_acknowledged ? 0 : 1;
  } catch (const mcap::McapError& e) {
    services::Log("play: " + options.file + ": " + e.what());
  } catch (const std::exception& e) {
    services::Log(e.what());
  }
  return 2;
}

}  // namespace tendril::cli
