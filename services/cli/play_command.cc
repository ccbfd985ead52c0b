// tendril-cli play: republish an MCAP recording on DDS.

#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <stdexcept>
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
  tendril-cli play FILE.mcap [--topics T]... [--rate R]
                   [--remap FROM:=TO ...] [--start-offset S] [--loop]
                   [--start-paused]
                   [--wait-for-subscribers N] [--wait-timeout S]
                   [--local] [--domain N]
      republish a recording on DDS with its recorded QoS, in log-time
      order at the recorded timing scaled by R; with N, first wait until
      every played topic has N matched readers; waits for reliable samples
      to be acknowledged before exiting
      --topics T         play only topic T (repeatable; default: all)
      --remap FROM:=TO   publish topic FROM under TO (repeatable)
      --start-offset S   start S seconds into the recording
      --loop             play again from the start (offset) until SIGINT
      --start-paused     wait before the first sample until Enter is
                         pressed on stdin or the player gets SIGUSR1
)";

std::atomic<bool> g_resume{false};
void OnResumeSignal(int) { g_resume = true; }

// True once SIGUSR1 came or a line was read from stdin (at EOF, stdin is
// no longer watched: only the signal resumes).
bool ResumeRequested() {
  static bool stdin_open = true;
  if (g_resume) return true;
  if (!stdin_open) return false;
  pollfd p{STDIN_FILENO, POLLIN, 0};
  if (poll(&p, 1, 0) <= 0) return false;
  char buf[256];
  const ssize_t n = read(STDIN_FILENO, buf, sizeof buf);
  if (n <= 0) {
    stdin_open = false;
    return false;
  }
  return std::memchr(buf, '\n', static_cast<size_t>(n)) != nullptr;
}

}  // namespace

int PlayCommand(int argc, char** argv) {
  services::NodeArgs node_args;
  std::vector<std::string> positionals;
  std::vector<std::string> topics, remaps;
  double rate = 1.0, wait_timeout = 30.0, start_offset = 0.0;
  long wait_for = 0;
  bool loop = false, start_paused = false;
  services::ArgParser args("tendril-cli play", kPlayUsage);
  node_args.AddTo(&args);
  args.Repeated("--topics", &topics);
  args.Number("--rate", &rate, 1e-3, 1e3);
  args.Integer("--wait-for-subscribers", &wait_for, 0, 1000);
  args.Number("--wait-timeout", &wait_timeout, 0.0, 86400.0);
  args.Repeated("--remap", &remaps);
  args.Number("--start-offset", &start_offset, 0.0, 1e9);
  args.Flag("--loop", &loop);
  args.Flag("--start-paused", &start_paused);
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
  options.start_offset_s = start_offset;
  options.loop = loop;
  options.start_paused = start_paused;
  try {
    for (const std::string& r : remaps) options.remaps.push_back(ParseRemap(r));
  } catch (const std::invalid_argument& e) {
    services::Log(e.what());
    return 2;
  }
  options.wait_for_subscribers = static_cast<int>(wait_for);
  options.wait_timeout_s = wait_timeout;
  options.node = node_args.options();
  try {
    McapPlayer player(options);
    if (start_paused) {
      std::signal(SIGUSR1, OnResumeSignal);
      services::Log("paused: press Enter, or send SIGUSR1 (kill -USR1 " +
                    std::to_string(getpid()) + "), to start");
    }
    const PlayResult r = player.Play([] { return services::StopRequested(); },
                                     [] {
                                       if (!ResumeRequested()) return false;
                                       services::Log("resumed");
                                       return true;
                                     });
    for (const auto& [topic, n] : r.per_topic) {
      std::printf("%-36s %8llu published\n", topic.c_str(),
                  static_cast<unsigned long long>(n));
    }
    std::printf("published %llu samples in %llu passes%s%s\n",
                static_cast<unsigned long long>(r.published),
                static_cast<unsigned long long>(r.passes),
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
