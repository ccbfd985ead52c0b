#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tendril/executor/setpoint_streamer.h"
#include "tendril/geometry/feasibility_checker.h"
#include "tendril/model/scene.h"
#include "tendril/perception/depth_noise_model.h"

namespace tendril::sim {

/// Options of SimCore; every field has a default.
struct SimCoreOptions {
  double rate_hz = 200.0;  ///< Steps (and arm states) per second.
  /// The arm's rate limits relative to the executor's defaults: faster, so
  /// the arm keeps up with what it is commanded.
  double speed_scale = 1.5;
  double insertion_m = 0.3;          ///< Slide in over this before C0; 0: none.
  double insertion_speed_mps = 0.2;  ///< Speed of the slide.
};

/// The simulated arm without any middleware: the contracted arm slides in
/// along its base axis to C0 (an insertion stage), then moves toward the
/// newest commanded setpoint under per-section rate limits; it reports the
/// contacts and collisions of where it is.
///
/// Commands that arrive while the arm is still sliding in, or whose sequence
/// number is not newer than the last one taken, are ignored.
class SimCore {
 public:
  /// Throws std::invalid_argument on a non-positive rate, speed scale or
  /// insertion speed, or a negative insertion.
  SimCore(const planner::Scene& scene, const SimCoreOptions& options);

  /// A commanded setpoint (already validated against the arm's limits).
  /// Returns false when it was ignored (not in yet, or an old sequence).
  bool OnCommand(const planner::Configuration& setpoint,
                 std::uint64_t sequence);
  /// Advances one period (1 / rate_hz seconds).
  void Step();

  /// The arm's measured configuration.
  const planner::Configuration& measured() const { return arm_.setpoint(); }
  /// Insertion still to go, metres (0 once the arm is in at C0).
  double insertion() const { return insertion_; }
  bool in() const { return insertion_ == 0.0; }
  /// What the arm touches now: the feasibility verdict with contacts, and
  /// the first colliding section when it is infeasible.
  planner::FeasibilityResult Observe() const;
  double period_s() const { return 1.0 / options_.rate_hz; }
  /// Log lines since the last call, oldest first.
  std::vector<std::string> TakeLog();

 private:
  SimCoreOptions options_;
  planner::FeasibilityChecker checker_;
  executor::SetpointStreamer arm_;
  double insertion_ = 0.0;
  bool any_command_ = false;
  std::uint64_t last_sequence_ = 0;
  std::vector<std::string> log_;
};

/// Options of ArmStateNoise; every field has a default (no noise).
struct ArmStateNoiseOptions {
  double length_sigma = 0.0;  ///< Per section, on s_i, metres.
  double bend_sigma = 0.0;    ///< Per section, on the bend κ_i·s_i, radians.
  std::uint64_t seed = 2;
};

/// Noise on the arm state the simulator reports (a real arm's sensing is
/// not exact); the simulated arm itself is unchanged. Gaussian per section
/// on the length and on the bending angle, the result clamped to the
/// section's limits (so the state stays valid); φ is left as it is. Seeded:
/// the same calls give the same noise.
class ArmStateNoise {
 public:
  /// Throws std::invalid_argument when a sigma is negative or not finite.
  ArmStateNoise(const planner::ArmModel& arm,
                const ArmStateNoiseOptions& options);
  /// C as reported: C itself when both sigmas are 0.
  planner::Configuration Apply(const planner::Configuration& C);

 private:
  planner::ArmModel arm_;
  ArmStateNoiseOptions options_;
  perception::DepthNoiseModel rng_;  // Its seeded Gaussian draws.
};

}  // namespace tendril::sim
