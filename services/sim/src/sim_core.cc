#include "tendril/sim/sim_core.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tendril::sim {
namespace {

const SimCoreOptions& Checked(const SimCoreOptions& o) {
  if (!(o.rate_hz > 0.0) || !(o.speed_scale > 0.0) ||
      !(o.insertion_speed_mps > 0.0) || !(o.insertion_m >= 0.0) ||
      !std::isfinite(o.rate_hz + o.speed_scale + o.insertion_m +
                     o.insertion_speed_mps)) {
    throw std::invalid_argument(
        "sim: rate, speed scale and insertion speed must be positive, the "
        "insertion >= 0");
  }
  return o;
}

std::vector<executor::SectionRateLimit> Limits(const planner::ArmModel& arm,
                                               double scale) {
  executor::SectionRateLimit limit;
  limit.length *= scale;
  limit.curvature *= scale;
  limit.phi *= scale;
  return std::vector<executor::SectionRateLimit>(arm.num_sections(), limit);
}

}  // namespace

SimCore::SimCore(const planner::Scene& scene, const SimCoreOptions& options)
    : options_(Checked(options)),
      checker_(scene),
      arm_(scene.arm, Limits(scene.arm, options.speed_scale)),
      insertion_(options.insertion_m) {
  arm_.Reset(scene.initial);
  if (insertion_ > 0.0) {
    log_.push_back("sliding in over " + std::to_string(insertion_) + " m");
  }
}

bool SimCore::OnCommand(const planner::Configuration& setpoint,
                        std::uint64_t sequence) {
  if (!in()) return false;  // Not in yet: the arm holds C0.
  if (any_command_ && sequence <= last_sequence_) return false;
  last_sequence_ = sequence;
  any_command_ = true;
  const planner::Configuration now = arm_.setpoint();
  arm_.Reset(now);
  arm_.Push(setpoint);
  return true;
}

void SimCore::Step() {
  arm_.Step(period_s());
  if (insertion_ > 0.0) {
    insertion_ =
        std::max(0.0, insertion_ - options_.insertion_speed_mps * period_s());
    if (insertion_ == 0.0) log_.push_back("in: the arm is at C0");
  }
}

planner::FeasibilityResult SimCore::Observe() const {
  planner::FeasibilityRequest request;
  request.compute_contacts = true;
  return checker_.Check(arm_.setpoint(), request);
}

std::vector<std::string> SimCore::TakeLog() {
  std::vector<std::string> out;
  out.swap(log_);
  return out;
}

namespace {

perception::DepthNoiseOptions SeedOnly(const ArmStateNoiseOptions& o) {
  if (!(o.length_sigma >= 0.0) || !(o.bend_sigma >= 0.0) ||
      !std::isfinite(o.length_sigma) || !std::isfinite(o.bend_sigma)) {
    throw std::invalid_argument(
        "arm state noise: sigmas must be finite and >= 0");
  }
  perception::DepthNoiseOptions d;
  d.seed = o.seed;
  return d;
}

}  // namespace

ArmStateNoise::ArmStateNoise(const planner::ArmModel& arm,
                             const ArmStateNoiseOptions& options)
    : arm_(arm), options_(options), rng_(SeedOnly(options)) {}

planner::Configuration ArmStateNoise::Apply(const planner::Configuration& C) {
  if (options_.length_sigma == 0.0 && options_.bend_sigma == 0.0) return C;
  planner::Configuration out = C;
  for (size_t i = 0; i < out.size() && i < arm_.sections.size(); ++i) {
    const planner::SectionLimits& lim = arm_.sections[i];
    planner::SectionConfig& c = out[i];
    const double bend = c.curvature * c.length;
    c.length = std::clamp(c.length + options_.length_sigma * rng_.Gaussian(),
                          lim.length_min, lim.length_max);
    const double noisy_bend = bend + options_.bend_sigma * rng_.Gaussian();
    c.curvature = c.length > 0.0 ? std::clamp(noisy_bend / c.length, 0.0,
                                              lim.curvature_max)
                                 : c.curvature;
  }
  return out;
}

}  // namespace tendril::sim
