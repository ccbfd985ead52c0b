#pragma once

#include <random>
#include <string>
#include <vector>

#include "tendril/geometry/feasibility_checker.h"
#include "tendril/model/arm_model.h"
#include "tendril/model/configuration.h"
#include "tendril/model/step_sizes.h"

namespace tendril::planner {

/// Options of PlanConfigurationPath; every field has a default.
struct ConfigurationPathRequest {
  /// Steps of the knots: a path's consecutive configurations differ by at
  /// most one step in every variable (φ by at most step.phi).
  StepSizes step;
  /// How far a tree grows toward a sample at once, in steps.
  double extend_steps = 4.0;
  /// Samples drawn before giving up (each costs one or more checks).
  int max_samples = 600;
  /// Fraction of samples drawn near the straight line from start to goal
  /// (the rest uniformly within the limits), with this spread in steps.
  double line_fraction = 0.7;
  double line_spread_steps = 12.0;
  /// Rounds of shortcutting of a path found.
  int shortcut_rounds = 40;
  /// Resolution of every edge's motion check (FeasibilityChecker::CheckMotion).
  double motion_resolution = 0.002;
};

/// What PlanConfigurationPath found.
struct ConfigurationPathResult {
  bool found = false;
  /// start, ..., goal: every configuration feasible and within the limits,
  /// every straight line between neighbours feasible by CheckMotion, and
  /// neighbours at most one step apart.
  std::vector<Configuration> path;
  int samples = 0;  ///< Samples drawn.
  std::string message;
};

/// A feasible path in configuration space from `start` to `goal`
/// (bidirectional rapidly-exploring random trees, then shortcuts).
///
/// Deterministic for a given `rng` state. Both ends must be feasible and
/// within the limits, else no path (message says which). Throws
/// std::invalid_argument when a configuration does not match the arm.
ConfigurationPathResult PlanConfigurationPath(
    const FeasibilityChecker& checker, const Configuration& start,
    const Configuration& goal, const ConfigurationPathRequest& request,
    std::mt19937_64* rng);

}  // namespace tendril::planner
