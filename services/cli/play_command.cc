// tendril-cli play: republish an MCAP recording on DDS.

#include <cstdio>
#include <string>
#include <vector>

#include "cli_commands.h"
#include "recorder/mcap_player.h"
#include "tendril/mcap/mcap_error.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/log.h"
#include "tendril/services/node.h"
#include "tendril/services/stop_signal.h"

namespace tendril::cli {

namespace {

constexpr const char* kPlayUsage = R"(usage:
  tendril-cli play FILE.mcap [--topics T ...] [--rate R]
                   [--wait-for-subscribers N] [--wait-timeout S]
                   [--local] [--domain N]
      republish a recording on DDS with its recorded QoS, in log-time
      order at the recorded timing scaled by R; with N, first wait until
      every played topic has N matched readers; waits for reliable samples
      to be acknowledged before exiting
)";

}  // namespace

int PlayCommand(int argc, char** argv) {
  services::NodeArgs node_args;
  std::vector<std::string> positionals;
  std::vector<std::string> topics;
  double rate = 1.0, wait_timeout = 30.0;
  long wait_for = 0;
  services::ArgParser args("tendril-cli play", kPlayUsage);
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
