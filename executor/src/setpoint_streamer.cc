#include "tendril/executor/setpoint_streamer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tendril/model/configuration.h"

namespace tendril::executor {

SetpointStreamer::SetpointStreamer(planner::ArmModel arm,
                                   std::vector<SectionRateLimit> limits)
    : arm_(std::move(arm)), limits_(std::move(limits)) {
  if (static_cast<int>(limits_.size()) != arm_.num_sections()) {
    throw std::invalid_argument(
        "SetpointStreamer: one rate limit per section is needed");
  }
  for (const SectionRateLimit& l : limits_) {
    if (!(l.length > 0) || !(l.curvature > 0) || !(l.phi > 0)) {
      throw std::invalid_argument("SetpointStreamer: rates must be positive");
    }
  }
}

void SetpointStreamer::Reset(const planner::Configuration& current) {
  setpoint_ = current;
  segment_start_ = current;
  queue_.clear();
  u_ = 0.0;
  reached_ = 0;
}

void SetpointStreamer::Push(const planner::Configuration& knot) {
  queue_.push_back(knot);
}

double SetpointStreamer::MoveDuration(const planner::Configuration& A,
                                      const planner::Configuration& B) const {
  double t = 0.0;
  for (size_t k = 0; k < A.size() && k < limits_.size(); ++k) {
    t = std::max(
        {t, std::abs(B[k].length - A[k].length) / limits_[k].length,
         std::abs(B[k].curvature - A[k].curvature) / limits_[k].curvature,
         std::abs(planner::WrapAngle(B[k].phi - A[k].phi)) / limits_[k].phi});
  }
  return t;
}

const planner::Configuration& SetpointStreamer::Step(double dt) {
  double time_left = std::max(dt, 0.0);
  while (!queue_.empty() && time_left > 0.0) {
    const planner::Configuration& target = queue_.front();
    const double duration = MoveDuration(segment_start_, target);
    const double remaining = (1.0 - u_) * duration;
    if (remaining <= time_left) {
      // Reach this knot exactly and go on to the next with the time left.
      time_left -= remaining;
      setpoint_ = target;
      segment_start_ = target;
      queue_.pop_front();
      u_ = 0.0;
      ++reached_;
    } else {
      u_ += time_left / duration;
      setpoint_ = planner::Interpolate(segment_start_, target, u_);
      time_left = 0.0;
    }
  }
  return setpoint_;
}

}  // namespace tendril::executor
