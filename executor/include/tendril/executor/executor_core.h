#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "tendril/executor/knot_validator.h"
#include "tendril/executor/setpoint_streamer.h"
#include "tendril/model/arm_model.h"

namespace tendril::executor {

/// What the executor is doing (rt/tendril/executor/status says the same).
enum class ExecutorState { kIdle, kMoving, kHolding, kStaleState, kAborted };

/// An operator's command (rt/tendril/executor/control).
enum class ControlCommand { kHold, kResume, kAbort };

/// Options of ExecutorCore; every field has a default.
struct ExecutorCoreOptions {
  double rate_hz = 500.0;       ///< Commands per second.
  double stale_after_s = 0.05;  ///< Arm state older than this stops streaming.
  SectionRateLimit rate_limit;  ///< The same for every section.
  KnotValidatorOptions validation;
  /// A status report goes out at least this often, and at every change.
  double status_period_s = 0.05;
};

/// One knot of a plan as the executor receives it.
struct KnotInput {
  std::uint64_t plan_id = 0;
  std::uint32_t index = 0;
  planner::Configuration C;
};

/// The executor's report (rt/tendril/executor/status).
struct ExecutorReport {
  std::uint64_t plan_id = 0;
  ExecutorState state = ExecutorState::kIdle;
  std::uint32_t knot_index = 0;  ///< The last knot the setpoint reached.
  std::uint32_t rejected_knots = 0;
  std::string message;  ///< Why the last knot was rejected, if one was.
};

/// What one period asks the adapter to do.
struct ExecutorTick {
  bool send_command = false;  ///< Stream `setpoint` now.
  planner::Configuration setpoint;
  bool send_report = false;  ///< Publish report() now.
};

/// The executor's logic without any middleware: arm states, knots and
/// control commands in; one setpoint per period and status reports out.
///
/// Knots wait until the first arm state after insertion is known (the
/// continuity check needs where the arm is), are validated against the last
/// accepted one and then streamed along straight lines under the rate
/// limits (SetpointStreamer). With no knot left it holds the last setpoint;
/// arm state older than stale_after_s stops streaming until state returns;
/// hold, resume and abort do what they say. Lines worth logging are kept
/// for TakeLog(). Not thread-safe: one thread calls everything.
class ExecutorCore {
 public:
  /// Throws std::invalid_argument on a non-positive rate, staleness or
  /// status period, or bad rate limits.
  ExecutorCore(const planner::ArmModel& arm,
               const ExecutorCoreOptions& options);

  /// The measured configuration at monotonic time now_s, with the insertion
  /// stage's distance still to go (0 once the arm is in). Throws
  /// std::invalid_argument, changing nothing, when the configuration does
  /// not fit the arm or is not finite, or the insertion is not a finite
  /// distance >= 0.
  void OnArmState(const planner::Configuration& measured, double insertion,
                  double now_s);
  /// A decoded knot: queued, then validated once the arm state is known.
  void OnKnot(const KnotInput& knot);
  /// A knot that did not decode: counted as rejected, with the reason.
  void OnMalformedKnot(const std::string& why);
  /// An operator's command.
  void OnControl(ControlCommand command);
  /// One period at monotonic time now_s (call it rate_hz times a second).
  ExecutorTick Tick(double now_s);

  /// The latest report.
  const ExecutorReport& report() const { return report_; }
  /// The command period in seconds.
  double period_s() const { return 1.0 / options_.rate_hz; }
  /// Log lines since the last call, oldest first.
  std::vector<std::string> TakeLog();

 private:
  void AcceptPendingKnots();
  void Note(std::string line) { log_.push_back(std::move(line)); }

  planner::ArmModel arm_;
  ExecutorCoreOptions options_;
  KnotValidator validator_;
  SetpointStreamer streamer_;
  StateWatchdog watchdog_;
  bool started_ = false, holding_ = false, aborted_ = false, stale_ = false;
  bool waiting_for_insertion_ = false;
  planner::Configuration last_accepted_;
  std::deque<KnotInput> pending_;
  std::deque<std::uint32_t> queued_indices_;
  ExecutorReport report_;
  bool have_reported_ = false;
  double next_report_s_ = 0.0;
  std::vector<std::string> log_;
};

}  // namespace tendril::executor
