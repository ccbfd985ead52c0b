#pragma once

#include <deque>
#include <vector>

#include "tendril/model/arm_model.h"

namespace tendril::executor {

/// The fastest one section may change, per second.
struct SectionRateLimit {
  double length = 0.05;    ///< m/s.
  double curvature = 5.0;  ///< (1/m)/s.
  double phi = 1.0;        ///< rad/s.
};

/// Moves a setpoint along the straight lines between successive knots
/// (configuration space, planner::Interpolate), never faster than the
/// per-section rate limits: the executor's motion model.
///
/// Each Step(dt) advances the line parameter by the largest amount for which
/// no variable of any section exceeds its rate, so every setpoint lies on the
/// segment between two queued knots and the arm reaches each knot exactly.
/// When the queue runs empty the setpoint holds at the last knot.
class SetpointStreamer {
 public:
  /// Throws std::invalid_argument when the limits do not match the arm's
  /// sections or a rate is not positive.
  SetpointStreamer(planner::ArmModel arm, std::vector<SectionRateLimit> limits);

  /// Starts (again) from `current`, dropping queued knots.
  void Reset(const planner::Configuration& current);

  /// Queues a knot to move to after the ones already queued.
  void Push(const planner::Configuration& knot);

  /// Advances by dt seconds and returns the new setpoint.
  const planner::Configuration& Step(double dt);

  /// The setpoint now.
  const planner::Configuration& setpoint() const { return setpoint_; }
  /// True when there is no knot left to move to (the setpoint holds).
  bool holding() const { return queue_.empty(); }
  /// Knots reached since Reset.
  int reached() const { return reached_; }
  int queued() const { return static_cast<int>(queue_.size()); }

  /// The time a rate-limited straight move from A to B takes.
  double MoveDuration(const planner::Configuration& A,
                      const planner::Configuration& B) const;

 private:
  planner::ArmModel arm_;
  std::vector<SectionRateLimit> limits_;
  planner::Configuration setpoint_;
  planner::Configuration segment_start_;
  std::deque<planner::Configuration> queue_;
  double u_ = 0.0;  // Along segment_start_ → queue_.front().
  int reached_ = 0;
};

/// Notices when the arm's measured state stops arriving.
class StateWatchdog {
 public:
  /// Stale after `timeout_s` without a state (default 50 ms).
  explicit StateWatchdog(double timeout_s = 0.05) : timeout_s_(timeout_s) {}
  /// A state arrived at time t (seconds, any monotonic clock).
  void Feed(double t) {
    last_ = t;
    fed_ = true;
  }
  /// True when no state came in the last timeout, or none ever did.
  bool Stale(double now) const { return !fed_ || now - last_ > timeout_s_; }

 private:
  double timeout_s_;
  double last_ = 0.0;
  bool fed_ = false;
};

}  // namespace tendril::executor
