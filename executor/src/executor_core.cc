#include "tendril/executor/executor_core.h"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace tendril::executor {

namespace {

const ExecutorCoreOptions& Checked(const ExecutorCoreOptions& options) {
  if (!(options.rate_hz > 0.0) || !std::isfinite(options.rate_hz)) {
    throw std::invalid_argument("executor: the rate must be positive");
  }
  if (!(options.stale_after_s > 0.0) || !(options.status_period_s > 0.0)) {
    throw std::invalid_argument(
        "executor: staleness and status period must be positive");
  }
  return options;
}

}  // namespace

ExecutorCore::ExecutorCore(const planner::ArmModel& arm,
                           const ExecutorCoreOptions& options)
    : arm_(arm),
      options_(Checked(options)),
      validator_(arm, options.validation),
      streamer_(arm, std::vector<SectionRateLimit>(arm.num_sections(),
                                                   options.rate_limit)),
      watchdog_(options.stale_after_s) {}

void ExecutorCore::OnArmState(const planner::Configuration& measured,
                              double insertion, double now_s) {
  if (!std::isfinite(insertion) || insertion < 0.0) {
    throw std::invalid_argument("insertion is not a finite distance >= 0");
  }
  if (static_cast<int>(measured.size()) != arm_.num_sections()) {
    throw std::invalid_argument(
        "the state has " + std::to_string(measured.size()) +
        " sections, the arm " + std::to_string(arm_.num_sections()));
  }
  for (const planner::SectionConfig& s : measured) {
    if (!std::isfinite(s.length) || !std::isfinite(s.curvature) ||
        !std::isfinite(s.phi)) {
      throw std::invalid_argument("the state is not finite");
    }
  }
  watchdog_.Feed(now_s);
  // Knots are planned for the arm at its base pose: nothing streams while
  // it is still sliding in.
  if (!started_ && insertion > 0.0) {
    if (!waiting_for_insertion_) Note("waiting for the arm to slide in");
    waiting_for_insertion_ = true;
    return;
  }
  if (!started_) {
    streamer_.Reset(measured);
    last_accepted_ = measured;
    started_ = true;
    Note("first arm state: streaming can start");
  }
}

void ExecutorCore::OnKnot(const KnotInput& knot) { pending_.push_back(knot); }

void ExecutorCore::OnMalformedKnot(const std::string& why) {
  ++report_.rejected_knots;
  report_.message = "rejected a malformed knot: " + why;
  Note(report_.message);
}

void ExecutorCore::OnControl(ControlCommand command) {
  switch (command) {
    case ControlCommand::kHold:
      holding_ = true;
      Note("hold");
      break;
    case ControlCommand::kResume:
      holding_ = false;
      aborted_ = false;
      Note("resume");
      break;
    case ControlCommand::kAbort:
      aborted_ = true;
      Note("abort: streaming stopped");
      break;
  }
}

void ExecutorCore::AcceptPendingKnots() {
  // Continuity is checked against where the arm is: knots wait for it.
  while (started_ && !pending_.empty()) {
    const KnotInput knot = std::move(pending_.front());
    pending_.pop_front();
    const KnotVerdict v = validator_.Check(knot.C, &last_accepted_);
    if (!v.ok) {
      ++report_.rejected_knots;
      report_.message =
          "rejected knot " + std::to_string(knot.index) + ": " + v.reason;
      Note(report_.message);
      continue;
    }
    report_.plan_id = knot.plan_id;
    streamer_.Push(knot.C);
    queued_indices_.push_back(knot.index);
    last_accepted_ = knot.C;
  }
}

ExecutorTick ExecutorCore::Tick(double now_s) {
  AcceptPendingKnots();
  ExecutorTick tick;
  ExecutorState s = ExecutorState::kIdle;
  if (started_ && watchdog_.Stale(now_s)) {
    s = ExecutorState::kStaleState;
    if (!stale_) Note("arm state is stale: streaming stopped");
    stale_ = true;
  } else if (aborted_) {
    s = ExecutorState::kAborted;
  } else if (started_) {
    if (stale_) Note("arm state is back: streaming again");
    stale_ = false;
    const int before = streamer_.reached();
    if (!holding_) streamer_.Step(period_s());
    for (int k = before; k < streamer_.reached(); ++k) {
      report_.knot_index = queued_indices_.front();
      queued_indices_.pop_front();
    }
    tick.send_command = true;
    tick.setpoint = streamer_.setpoint();
    s = holding_ || streamer_.holding() ? ExecutorState::kHolding
                                        : ExecutorState::kMoving;
  }
  if (!have_reported_ || s != report_.state || now_s >= next_report_s_) {
    report_.state = s;
    tick.send_report = true;
    have_reported_ = true;
    next_report_s_ = now_s + options_.status_period_s;
  }
  return tick;
}

std::vector<std::string> ExecutorCore::TakeLog() {
  std::vector<std::string> out;
  out.swap(log_);
  return out;
}

}  // namespace tendril::executor
