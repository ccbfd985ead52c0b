// tendril-executor: streams arm commands at a fixed rate along the straight
// lines between the planner's knots, under per-section rate limits. Every
// knot is checked first (finite, within limits, continuous with the last);
// a bad one is rejected with a status message. With no knot left it holds
// the last setpoint; when arm state goes stale it stops streaming and says
// so; rt/tendril/executor/control holds, resumes or aborts.

#include <sys/prctl.h>
#include <time.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>

#include "tendril/executor/knot_validator.h"
#include "tendril/executor/setpoint_streamer.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/msg/ExecutorPubSubTypes.h"
#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/services/codec.h"
#include "tendril/services/node.h"
#include "tendril/services/topics.h"

namespace {

using namespace tendril;
using services::topics::kArmCommand;

constexpr const char* kUsage =
    R"(usage: tendril-executor --scene SCENE [options]

Streams arm commands along the planner's knots (rt/tendril/planner/knots ->
rt/tendril/arm/command), reports on rt/tendril/executor/status.

options:
  --scene FILE        the scene (arm limits and sections)      (required)
  --rate HZ           command rate                              (500)
  --stale-ms MS       arm state older than this stops streaming (50)
  --length-rate R     per-section rate limits: m/s              (0.05)
  --curvature-rate R  (1/m)/s                                   (5)
  --phi-rate R        rad/s                                     (1)
  --local             keep DDS traffic on this machine
  --domain N          DDS domain id (default: profile / TENDRIL_DOMAIN_ID)
  -h, --help
)";

void Log(const char* fmt, const std::string& text) {
  std::fprintf(stderr, "tendril-executor: ");
  std::fprintf(stderr, fmt, text.c_str());
  std::fprintf(stderr, "\n");
}

/// Sleeps until `deadline` with an absolute CLOCK_MONOTONIC timer (the
/// clock of steady_clock): no oversleep from a preemption between reading
/// the clock and going to sleep. Returns early on a stop signal.
void SleepUntil(std::chrono::steady_clock::time_point deadline) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      deadline.time_since_epoch())
                      .count();
  const timespec ts{static_cast<time_t>(ns / 1000000000),
                    static_cast<long>(ns % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) ==
             EINTR &&
         !services::StopRequested()) {
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_path;
  double rate = 500.0, stale_ms = 50.0;
  executor::SectionRateLimit limit;
  services::NodeOptions node_options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto number = [&](double* out) {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      *out = std::strtod(argv[++i], &end);
      return *end == '\0' && *out > 0.0;
    };
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--scene" && i + 1 < argc) {
      scene_path = argv[++i];
    } else if (a == "--rate") {
      if (!number(&rate)) return Log("%s", "--rate needs a positive number"), 2;
    } else if (a == "--stale-ms") {
      if (!number(&stale_ms))
        return Log("%s", "--stale-ms needs a positive number"), 2;
    } else if (a == "--length-rate") {
      if (!number(&limit.length)) return Log("%s", "bad --length-rate"), 2;
    } else if (a == "--curvature-rate") {
      if (!number(&limit.curvature))
        return Log("%s", "bad --curvature-rate"), 2;
    } else if (a == "--phi-rate") {
      if (!number(&limit.phi)) return Log("%s", "bad --phi-rate"), 2;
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
  const planner::ArmModel& arm = scene.arm;
  executor::KnotValidator validator(arm);
  executor::SetpointStreamer streamer(
      arm, std::vector<executor::SectionRateLimit>(arm.num_sections(), limit));
  executor::StateWatchdog watchdog(stale_ms / 1e3);

  services::InstallStopSignals();
  try {
    services::Node node("tendril-executor", node_options);
    auto knots = node.MakeReader<msg::KnotConfigurationPubSubType>(
        services::topics::kKnots, "knot_reader");
    auto states = node.MakeReader<msg::ArmStatePubSubType>(
        services::topics::kArmState, "sensor_reader");
    auto control = node.MakeReader<msg::ExecutorControlPubSubType>(
        services::topics::kExecutorControl, "request_reader");
    auto commands = node.MakeWriter<msg::ArmCommandPubSubType>(
        kArmCommand, "command_writer");
    auto status_writer = node.MakeWriter<msg::ExecutorStatusPubSubType>(
        services::topics::kExecutorStatus, "latched_writer");
    Log("streaming at %s Hz; waiting for arm state and knots",
        std::to_string(rate));

    bool started = false, holding = false, aborted = false, stale = false;
    bool waiting_for_insertion = false;
    planner::Configuration last_accepted;
    std::deque<std::uint32_t> queued_indices;
    std::deque<msg::KnotConfiguration> pending;
    std::uint32_t reached_index = 0, rejected = 0;
    std::uint64_t plan_id = 0, sequence = 0;
    std::string message;
    msg::ExecutorState last_state = msg::EXECUTOR_IDLE;
    double next_status = 0.0;
    const auto period = std::chrono::duration<double>(1.0 / rate);
    // Wake-ups of this (streaming) thread are not rounded up by the default
    // 50 us timer slack; DDS threads, created before, keep theirs.
    prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
    auto next_tick = std::chrono::steady_clock::now();

    while (!services::StopRequested()) {
      const double now = services::MonotonicSeconds();
      msg::ArmState state;
      while (states.Take(&state)) {
        try {
          const planner::Configuration measured =
              services::FromMsg(state.measured(), arm);
          if (!std::isfinite(state.insertion()) || state.insertion() < 0.0) {
            throw services::CodecError("insertion is not a finite distance");
          }
          watchdog.Feed(now);
          // Knots are planned for the arm at its base pose: nothing streams
          // while it is still sliding in.
          if (!started && state.insertion() > 0.0) {
            if (!waiting_for_insertion) {
              Log("%s", "waiting for the arm to slide in");
            }
            waiting_for_insertion = true;
            continue;
          }
          if (!started) {
            streamer.Reset(measured);
            last_accepted = measured;
            started = true;
            Log("first arm state: %s", "streaming can start");
          }
        } catch (const services::CodecError& e) {
          Log("dropped a bad arm state: %s", e.what());
        }
      }
      // Knots wait until the arm's state is known: continuity is checked
      // against where the arm is.
      msg::KnotConfiguration incoming;
      while (knots.Take(&incoming)) pending.push_back(incoming);
      while (started && !pending.empty()) {
        const msg::KnotConfiguration knot_msg = pending.front();
        pending.pop_front();
        try {
          const planner::PlannedKnot knot = services::FromMsg(knot_msg, arm);
          const executor::KnotVerdict v =
              validator.Check(knot.C, &last_accepted);
          if (!v.ok) {
            ++rejected;
            message =
                "rejected knot " + std::to_string(knot.index) + ": " + v.reason;
            Log("%s", message);
            continue;
          }
          if (knot_msg.plan_id() != plan_id) plan_id = knot_msg.plan_id();
          streamer.Push(knot.C);
          queued_indices.push_back(knot_msg.index());
          last_accepted = knot.C;
        } catch (const services::CodecError& e) {
          ++rejected;
          message = std::string("rejected a malformed knot: ") + e.what();
          Log("%s", message);
        }
      }
      msg::ExecutorControl ctl;
      while (control.Take(&ctl)) {
        switch (ctl.command()) {
          case msg::EXECUTOR_HOLD:
            holding = true;
            Log("%s", "hold");
            break;
          case msg::EXECUTOR_RESUME:
            holding = false;
            aborted = false;
            Log("%s", "resume");
            break;
          case msg::EXECUTOR_ABORT:
            aborted = true;
            Log("%s", "abort: streaming stopped");
            break;
        }
      }

      msg::ExecutorState s = msg::EXECUTOR_IDLE;
      if (started && watchdog.Stale(now)) {
        s = msg::EXECUTOR_STALE_STATE;
        if (!stale) Log("%s", "arm state is stale: streaming stopped");
        stale = true;
      } else if (aborted) {
        s = msg::EXECUTOR_ABORTED;
      } else if (started) {
        if (stale) Log("%s", "arm state is back: streaming again");
        stale = false;
        const int before = streamer.reached();
        if (!holding) streamer.Step(period.count());
        for (int k = before; k < streamer.reached(); ++k) {
          reached_index = queued_indices.front();
          queued_indices.pop_front();
        }
        msg::ArmCommand cmd;
        cmd.header().stamp(services::ToTimeMsg(services::NowNanoseconds()));
        cmd.header().frame_id("arm");
        cmd.sequence_number(sequence++);
        cmd.setpoint(services::ToMsg(streamer.setpoint()));
        commands.Write(cmd);
        s = holding || streamer.holding() ? msg::EXECUTOR_HOLDING
                                          : msg::EXECUTOR_MOVING;
      }
      if (s != last_state || now >= next_status) {
        msg::ExecutorStatus st;
        st.header().stamp(services::ToTimeMsg(services::NowNanoseconds()));
        st.plan_id(plan_id);
        st.state(s);
        st.knot_index(reached_index);
        st.rejected_knots(rejected);
        st.message(message);
        status_writer.Write(st);
        last_state = s;
        next_status = now + 0.05;
      }
      next_tick +=
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
              period);
      SleepUntil(next_tick);
    }
    Log("%s", "stopping");
  } catch (const std::exception& e) {
    Log("%s", e.what());
    return 1;
  }
  return 0;
}
