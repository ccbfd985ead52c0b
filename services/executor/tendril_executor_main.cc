// tendril-executor: streams arm commands at a fixed rate along the straight
// lines between the planner's knots, under per-section rate limits. Every
// knot is checked first (finite, within limits, continuous with the last);
// a bad one is rejected with a status message. With no knot left it holds
// the last setpoint; when arm state goes stale it stops streaming and says
// so; rt/tendril/executor/control holds, resumes or aborts.

#include <cstdint>
#include <exception>
#include <string>

#include "tendril/executor/executor_core.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/msg/ExecutorPubSubTypes.h"
#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/codec.h"
#include "tendril/services/log.h"
#include "tendril/services/node.h"
#include "tendril/services/rate_loop.h"
#include "tendril/services/scene_file.h"
#include "tendril/services/supervision.h"

namespace {

using namespace tendril;
namespace topics = services::topics;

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
  --realtime PRIO     stream from a SCHED_FIFO thread of priority PRIO
                      (1-99) with memory locked; an error if the kernel
                      refuses (needs CAP_SYS_NICE / LimitRTPRIO=)  (off)
  --local             keep DDS traffic on this machine
  --domain N          DDS domain id (default: profile / TENDRIL_DOMAIN_ID)
  --profile NAME      participant profile (default TENDRIL_PARTICIPANT)
  --security DIR      DDS Security files of deploy/pki.sh (TENDRIL_SECURITY)
  --identity NAME     whose files in DIR (default: this service's)
  -h, --help
)";

msg::ExecutorState ToMsg(executor::ExecutorState s) {
  switch (s) {
    case executor::ExecutorState::kIdle:
      return msg::EXECUTOR_IDLE;
    case executor::ExecutorState::kMoving:
      return msg::EXECUTOR_MOVING;
    case executor::ExecutorState::kHolding:
      return msg::EXECUTOR_HOLDING;
    case executor::ExecutorState::kStaleState:
      return msg::EXECUTOR_STALE_STATE;
    case executor::ExecutorState::kAborted:
      return msg::EXECUTOR_ABORTED;
  }
  return msg::EXECUTOR_IDLE;
}

executor::ControlCommand FromMsg(msg::ExecutorCommandKind c) {
  switch (c) {
    case msg::EXECUTOR_HOLD:
      return executor::ControlCommand::kHold;
    case msg::EXECUTOR_RESUME:
      return executor::ControlCommand::kResume;
    case msg::EXECUTOR_ABORT:
      break;
  }
  return executor::ControlCommand::kAbort;  // Anything else stops: safe.
}

// Counts the knots that arrive from DDS, per plan, and notes any that does
// not follow the one before it (index + 1): what a test or an operator
// reads to see that every knot came, in order, over a lossy network.
class KnotArrivals {
 public:
  // Records the arrival of knot `index` of plan `plan_id`.
  void Note(std::uint64_t plan_id, std::uint32_t index) {
    if (count_ == 0 || plan_id != plan_id_) {
      if (count_ != 0) LogSummary();
      plan_id_ = plan_id;
      first_ = index;
      count_ = 0;
      out_of_sequence_ = 0;
    } else if (index != last_ + 1) {
      ++out_of_sequence_;
      services::Logf(
          "knot %u of plan %llu arrived after knot %u: out of sequence", index,
          static_cast<unsigned long long>(plan_id), last_);
    }
    last_ = index;
    ++count_;
  }

  // Logs the current plan's counts, if any knot came.
  void LogSummary() const {
    if (count_ == 0) return;
    services::Logf(
        "knots received for plan %llu: %llu, indices %u to %u, %llu out of "
        "sequence",
        static_cast<unsigned long long>(plan_id_),
        static_cast<unsigned long long>(count_), first_, last_,
        static_cast<unsigned long long>(out_of_sequence_));
  }

 private:
  std::uint64_t plan_id_ = 0;
  std::uint32_t first_ = 0;
  std::uint32_t last_ = 0;
  std::uint64_t count_ = 0;
  std::uint64_t out_of_sequence_ = 0;
};

// The DDS side of the executor: samples in, ExecutorCore, samples out.
int Run(const planner::ArmModel& arm, const executor::ExecutorCoreOptions& o,
        const services::NodeOptions& node_options, int realtime_priority) {
  executor::ExecutorCore core(arm, o);
  if (realtime_priority > 0) {
    // Before the Node: the DDS threads it starts inherit the policy, so a
    // receive thread holding a reader's lock the loop needs is not
    // preempted by ordinary work (priority inversion).
    services::RateLoop::UseRealtimeScheduling(realtime_priority);
    services::Logf(
        "streaming and DDS threads under SCHED_FIFO priority %d, memory "
        "locked",
        realtime_priority);
  }
  services::Node node("tendril-executor", node_options);
  auto knots =
      node.MakeReader<msg::KnotConfigurationPubSubType>(topics::kKnots);
  auto states = node.MakeReader<msg::ArmStatePubSubType>(topics::kArmState);
  auto control =
      node.MakeReader<msg::ExecutorControlPubSubType>(topics::kExecutorControl);
  auto commands =
      node.MakeWriter<msg::ArmCommandPubSubType>(topics::kArmCommand);
  auto status =
      node.MakeWriter<msg::ExecutorStatusPubSubType>(topics::kExecutorStatus);
  services::Logf("streaming at %g Hz; waiting for arm state and knots",
                 o.rate_hz);
  std::uint64_t sequence = 0;
  KnotArrivals arrivals;
  services::RateLoop loop(o.rate_hz);
  services::RateLoop::TightenTimerSlack();  // This thread's wake-ups only.
  services::NotifyReady("streaming");
  do {
    services::NotifyAlive();
    const double now = services::MonotonicSeconds();
    msg::ArmState state;
    while (states.Take(&state)) {
      try {
        core.OnArmState(services::FromMsg(state.measured(), arm),
                        state.insertion(), now);
      } catch (const std::exception& e) {  // CodecError or invalid_argument.
        services::Log(std::string("dropped a bad arm state: ") + e.what());
      }
    }
    msg::KnotConfiguration knot;
    while (knots.Take(&knot)) {
      arrivals.Note(knot.plan_id(), knot.index());
      try {
        core.OnKnot(
            {knot.plan_id(), knot.index(), services::FromMsg(knot, arm).C});
      } catch (const services::CodecError& e) {
        core.OnMalformedKnot(e.what());
      }
    }
    msg::ExecutorControl ctl;
    while (control.Take(&ctl)) core.OnControl(FromMsg(ctl.command()));

    const executor::ExecutorTick tick = core.Tick(now);
    for (const std::string& line : core.TakeLog()) services::Log(line);
    if (tick.send_command) {
      msg::ArmCommand cmd;
      cmd.header().stamp(services::ToTimeMsg(services::NowNanoseconds()));
      cmd.header().frame_id("arm");
      cmd.sequence_number(sequence++);
      cmd.setpoint(services::ToMsg(tick.setpoint));
      commands.Write(cmd);
    }
    if (tick.send_report) {
      const executor::ExecutorReport& r = core.report();
      msg::ExecutorStatus st;
      st.header().stamp(services::ToTimeMsg(services::NowNanoseconds()));
      st.plan_id(r.plan_id);
      st.state(ToMsg(r.state));
      st.knot_index(r.knot_index);
      st.rejected_knots(r.rejected_knots);
      st.message(r.message);
      status.Write(st);
    }
  } while (loop.Sleep());
  arrivals.LogSummary();
  services::Log("stopping");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  services::SetLogProgram("tendril-executor");
  std::string scene_path;
  executor::ExecutorCoreOptions o;
  double stale_ms = 50.0;
  services::NodeArgs node_args;
  services::ArgParser args("tendril-executor", kUsage);
  args.Text("--scene", &scene_path);
  args.Require("--scene");
  args.Number("--rate", &o.rate_hz, 1.0, 10000.0);
  args.Number("--stale-ms", &stale_ms, 1.0, 60000.0);
  args.Number("--length-rate", &o.rate_limit.length, 1e-6, 10.0);
  args.Number("--curvature-rate", &o.rate_limit.curvature, 1e-6, 1000.0);
  args.Number("--phi-rate", &o.rate_limit.phi, 1e-6, 100.0);
  long realtime_priority = 0;
  args.Integer("--realtime", &realtime_priority, 1, 99);
  node_args.AddTo(&args);
  if (auto code = args.ParseOrExitCode(argc, argv)) return *code;
  o.stale_after_s = stale_ms / 1e3;
  const std::optional<planner::Scene> scene =
      services::LoadSceneOrLog(scene_path);
  if (!scene) return 2;
  services::InstallStopSignals();
  try {
    return Run(scene->arm, o, node_args.options(),
               static_cast<int>(realtime_priority));
  } catch (const std::exception& e) {
    services::Log(e.what());
    return 1;
  }
}
